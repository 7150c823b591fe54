#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "common/errors.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {
namespace {

const char* kRoom = R"(name: two_rooms
ceiling:
  height: 3.0
  regions:
    - {polygon: [[5, 0], [10, 0], [10, 6], [5, 6]], height: 4.5}
walls:
  - {from: [0, 0], to: [10, 0], thickness: 0.2}
  - {from: [10, 0], to: [10, 6]}
  - {from: [10, 6], to: [0, 6]}
  - {from: [0, 6], to: [0, 0]}
  - {from: [5, 0], to: [5, 2.5]}
  - {from: [5, 3.7], to: [5, 6]}
obstacles:
  - {shape: box, center: [2, 4.5], size: [1.2, 0.6], height: 0.75}
  - {shape: cylinder, center: [7.5, 3], radius: 0.3, height: ceiling, class: pillar}
trolleys:
  - {pose: [8, 1.5, 1.57]}
dock: {pose: [1, 1, 0], radius: 0.8}
start: [1.5, 3, 0]
)";

std::string expectError(const std::string& text) {
  try {
    parseWorldYaml(text, "w.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return "";
}

TEST(WorldYaml, LoadsEveryElement) {
  const World w = parseWorldYaml(kRoom, "w.yaml");
  EXPECT_EQ(w.name, "two_rooms");
  EXPECT_EQ(w.solids.size(), 8u);
  EXPECT_EQ(w.trolleys.size(), 1u);
  EXPECT_DOUBLE_EQ(w.ceilingAt({2, 2}), 3.0);
  EXPECT_DOUBLE_EQ(w.ceilingAt({7, 2}), 4.5);
  EXPECT_EQ(w.solids[7].label, PointClass::kPillar);
  EXPECT_TRUE(std::isinf(w.solids[7].z_max));
  EXPECT_DOUBLE_EQ(w.solids[6].z_max, 0.75);
  EXPECT_DOUBLE_EQ(w.dock.radius, 0.8);
}

TEST(WorldYaml, SaveAndLoadRoundTrip) {
  const World a = parseWorldYaml(kRoom, "w.yaml");
  const std::string path = (std::filesystem::temp_directory_path() / "trolleybot_roundtrip.yaml").string();
  saveWorldYaml(a, path);
  const World b = loadWorldYaml(path);
  ASSERT_EQ(a.solids.size(), b.solids.size());
  for (size_t i = 0; i < a.solids.size(); ++i) {
    EXPECT_NEAR((a.solids[i].center - b.solids[i].center).norm(), 0.0, 1e-4);
    EXPECT_EQ(a.solids[i].label, b.solids[i].label);
  }
  ASSERT_EQ(b.trolleys.size(), 1u);
  EXPECT_NEAR(b.trolleys[0].pose.yaw, 1.57, 1e-6);
  EXPECT_EQ(b.ceiling_regions.size(), 1u);
  std::remove(path.c_str());
}

TEST(WorldYaml, SyntaxErrorNamesLine) {
  const std::string msg = expectError("name: x\nwalls: [\n");
  EXPECT_NE(msg.find("w.yaml:"), std::string::npos) << msg;
}

TEST(WorldYaml, UnknownKeyNamesKeyAndLine) {
  std::string text = kRoom;
  text.replace(text.find("radius: 0.3,"), 12, "raduis: 0.3,");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("raduis"), std::string::npos) << msg;
  EXPECT_NE(msg.find("w.yaml:15"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'radius'"), std::string::npos) << msg;
}

TEST(WorldYaml, NegativeSizeIsRejected) {
  std::string text = kRoom;
  text.replace(text.find("size: [1.2, 0.6]"), 16, "size: [-1.2, 0.6]");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("size must be positive"), std::string::npos) << msg;
  EXPECT_NE(msg.find("obstacles[0].size"), std::string::npos) << msg;
}

TEST(WorldYaml, TrolleyInsideAWallIsRejected) {
  std::string text = kRoom;
  text.replace(text.find("pose: [8, 1.5, 1.57]"), 20, "pose: [5, 1.0, 0.0]");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("trolley 0 overlaps a wall"), std::string::npos) << msg;
  EXPECT_NE(msg.find("w.yaml:17"), std::string::npos) << msg;
}

TEST(WorldYaml, MissingDockUnknownShapeAndClass) {
  std::string no_dock = kRoom;
  no_dock.erase(no_dock.find("dock:"), no_dock.find("start:") - no_dock.find("dock:"));
  EXPECT_NE(expectError(no_dock).find("dock"), std::string::npos);
  std::string shape = kRoom;
  shape.replace(shape.find("shape: box"), 10, "shape: cone");
  EXPECT_NE(expectError(shape).find("unknown shape 'cone'"), std::string::npos);
  std::string cls = kRoom;
  cls.replace(cls.find("class: pillar"), 13, "class: column");
  EXPECT_NE(expectError(cls).find("unknown class 'column'"), std::string::npos);
  EXPECT_NE(expectError("name: empty\ndock: {pose: [0,0,0]}\nstart: [0,0,0]\n").find("no walls"), std::string::npos);
}

TEST(WorldSpec, BadSpecsGiveClearErrors) {
  EXPECT_THROW(loadWorld("gen:airport"), InputError);
  EXPECT_THROW(loadWorld("gen:office?seed=abc"), InputError);
  EXPECT_THROW(loadWorld("gen:office?colour=red"), InputError);
  EXPECT_THROW(loadWorld("/nonexistent/world.yaml"), InputError);
  EXPECT_THROW(loadWorld("world.txt"), InputError);
  try {
    loadWorld("gen:office?trolleys=-1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'trolleys'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trolleybot::hw::sim
