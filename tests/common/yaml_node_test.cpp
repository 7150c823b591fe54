#include "common/yaml_node.h"

#include <gtest/gtest.h>

namespace trolleybot {
namespace {

TEST(YamlNode, SyntaxErrorNamesSourceAndLine) {
  try {
    YamlNode::loadString("a: 1\nb: [1, 2\nc: 3\n", "test.yaml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("syntax"), std::string::npos) << e.what();
  }
}

TEST(YamlNode, UnknownKeyNamesLineKeyAndSuggestion) {
  const YamlNode root = YamlNode::loadString("section:\n  lambda1: 0.8\n  lamda2: 0.8\n", "p.yaml");
  try {
    root["section"].allowOnly({"lambda1", "lambda2"});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("p.yaml:3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("section.lamda2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'lambda2'"), std::string::npos) << msg;
  }
}

TEST(YamlNode, RangeAndTypeChecks) {
  const YamlNode root = YamlNode::loadString("x: 2.5\ny: abc\nz: [1, 2]\n", "r.yaml");
  double v = 0.0;
  readDouble(root, "x", v, 0.0, 5.0);
  EXPECT_DOUBLE_EQ(v, 2.5);
  EXPECT_THROW(readDouble(root, "x", v, 0.0, 1.0), InputError);
  EXPECT_THROW(readDouble(root, "y", v, 0.0, 1.0), InputError);
  double lo = 0, hi = 0;
  readInterval(root, "z", lo, hi, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(lo, 1.0);
  EXPECT_DOUBLE_EQ(hi, 2.0);
  double untouched = 7.0;
  readDouble(root, "absent", untouched, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(untouched, 7.0);
  try {
    readDouble(root, "x", v, 0.0, 1.0);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r.yaml:1: key 'x'"), std::string::npos) << e.what();
  }
}

TEST(YamlNode, OverridesReplaceExistingKeysOnly) {
  YamlNode root = YamlNode::loadString("a:\n  b: 1.0\n", "o.yaml");
  root.setPath("a.b", "2.5", "--set a.b=2.5");
  double v = 0.0;
  readDouble(root["a"], "b", v, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(v, 2.5);
  EXPECT_THROW(root.setPath("a.c", "1", "--set a.c=1"), InputError);
  EXPECT_THROW(root.setPath("x.b", "1", "--set x.b=1"), InputError);
  EXPECT_FALSE(root["a"].has("c"));
}

TEST(YamlNode, PolygonNeedsThreeVerticesAndArea) {
  const YamlNode root = YamlNode::loadString("p: [[0,0],[1,0]]\nq: [[0,0],[1,0],[2,0]]\nr: [[0,0],[1,0],[1,1]]\n", "g");
  EXPECT_THROW(root["p"].asPolygon(), InputError);
  EXPECT_THROW(root["q"].asPolygon(), InputError);
  EXPECT_EQ(root["r"].asPolygon().size(), 3u);
}

}  // namespace
}  // namespace trolleybot

// Found by fuzz_world_yaml (fuzz/crashes/world_yaml): a sequence where a
// key belongs is refused at load with its line, not left for a lookup to
// throw yaml-cpp's own error on.
TEST(YamlNode, AKeyThatIsASequenceIsRefusedAtLoadWithItsLine) {
  try {
    trolleybot::YamlNode::loadString("walls:\n  - {from: [0, 0], to: [1, 0]}\n  - { [12, 0], to: [12, 6]}\n", "w.yaml");
    FAIL() << "loaded";
  } catch (const trolleybot::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("w.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("a key must be a plain word"), std::string::npos) << e.what();
  }
}
