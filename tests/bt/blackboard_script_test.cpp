// Blackboards, SubTree remapping, scripting and pre/post conditions.

#include <gtest/gtest.h>

#include <cmath>

#include "bt/script.h"
#include "bt_test_util.h"

namespace trolleybot::bt {
namespace {

using testing::calls;
using testing::Harness;
using testing::inputs;
using S = NodeStatus;

Any eval(const std::string& code, Blackboard::Ptr bb = Blackboard::create()) {
  static const ScriptingEnums enums{{"RED", 1}, {"GREEN", 2}};
  return Script::parse(code).evaluate(*bb, &enums);
}

TEST(Script, ArithmeticPrecedenceAndTypes) {
  EXPECT_EQ(eval("1 + 2 * 3").toInt(), 7);
  EXPECT_EQ(eval("(1 + 2) * 3").toInt(), 9);
  EXPECT_DOUBLE_EQ(eval("7 / 2").toDouble(), 3.5);
  // As BT.CPP v4, arithmetic is computed in doubles.
  EXPECT_EQ(eval("8 / 2").kind(), Any::Kind::kDouble);
  EXPECT_DOUBLE_EQ(eval("8 / 2").toDouble(), 4.0);
  EXPECT_EQ(eval("1 + 2").kind(), Any::Kind::kDouble);
  EXPECT_EQ(eval("1 + 2").toString(), "3");
  EXPECT_TRUE(std::isinf(eval("1 / 0").toDouble()));
  EXPECT_GT(eval("1 / 0").toDouble(), 0.0);
  EXPECT_TRUE(std::isnan(eval("0 / 0").toDouble()));
  EXPECT_DOUBLE_EQ(eval("-2.5 * 2").toDouble(), -5.0);
  EXPECT_EQ(eval("0x10 | 1").toInt(), 17);
  EXPECT_EQ(eval("6 & 3").toInt(), 2);
  EXPECT_EQ(eval("5 ^ 1").toInt(), 4);
  EXPECT_EQ(eval("~0").toInt(), -1);
}

// Found by fuzz_script (fuzz/crashes/script): `~21.5e33` asks for the bits
// of a number no integer holds (undefined behaviour before the check).
TEST(Script, ANumberBeyondTheIntegerRangeIsAnErrorNotUndefinedBehaviour) {
  EXPECT_THROW(eval("~21.5e33"), RuntimeError);
  EXPECT_THROW(Any(1e300).toInt(), RuntimeError);
  EXPECT_EQ(eval("~0").toInt(), -1);
}

TEST(Script, ComparisonsLogicStringsTernaryEnums) {
  EXPECT_TRUE(eval("1 < 2 && 2 <= 2 && !(3 > 4) || false").truthy());
  EXPECT_TRUE(eval("1 < 2 < 3").truthy());
  EXPECT_FALSE(eval("3 > 2 > 1 && 1 > 2").truthy());
  EXPECT_EQ(eval("'ab' .. 'cd' .. 3").toString(), "abcd3");
  EXPECT_TRUE(eval("'abc' == 'abc' && 'a' != 'b'").truthy());
  EXPECT_EQ(eval("2 > 1 ? 'yes' : 'no'").toString(), "yes");
  EXPECT_EQ(eval("GREEN").toInt(), 2);
  EXPECT_TRUE(eval("c := RED; c == RED").truthy());
}

TEST(Script, AssignmentOperators) {
  auto bb = Blackboard::create();
  eval("a := 10; a += 5; a -= 1; a *= 2; a /= 4", bb);
  EXPECT_EQ(bb->get("a")->toInt(), 7);
  eval("s := 'x'; s += 'y'", bb);
  EXPECT_EQ(bb->get("s")->toString(), "xy");
  // Numbers stored as strings (from ports) take part in arithmetic.
  bb->set("n", Any("41"));
  EXPECT_EQ(eval("n + 1", bb).toInt(), 42);
  EXPECT_THROW(eval("missing = 1", bb), RuntimeError);  // '=' does not create
  EXPECT_THROW(eval("missing + 1", bb), RuntimeError);
  EXPECT_THROW(eval("1.5 | 1", bb), RuntimeError);
  EXPECT_THROW(Script::parse("99999999999999999999"), ScriptError);
  EXPECT_THROW(eval("'a' * 2", bb), RuntimeError);
  EXPECT_THROW(eval("RED := 3", bb), RuntimeError);
}

TEST(Script, SyntaxErrorsHaveAColumn) {
  for (const auto& [code, col] : std::vector<std::pair<std::string, int>>{
           {"a := ", 6}, {"a := (1 + 2", 12}, {"a := 'oops", 6}, {"1 +* 2", 4}, {"a := 1 b := 2", 8}, {"3x", 1}}) {
    try {
      Script::parse(code);
      ADD_FAILURE() << "no error for " << code;
    } catch (const ScriptError& e) {
      EXPECT_EQ(e.column, col) << code << ": " << e.what();
    }
  }
}

TEST(Blackboard, SubTreeRemappingLiteralsAndAutoremap) {
  const std::string subtrees = R"(
    <BehaviorTree ID="Explicit"><Script code="out := in * 10; secret := 1"/></BehaviorTree>
    <BehaviorTree ID="Auto"><Script code="shared := shared + 1; _mine := 5"/></BehaviorTree>)";
  Harness h(R"(<Sequence>
      <Script code="x := 4; shared := 1"/>
      <SubTree ID="Explicit" in="{x}" out="{y}"/>
      <SubTree ID="Explicit" in="7" out="{z}"/>
      <SubTree ID="Auto" _autoremap="true"/>
    </Sequence>)",
            subtrees);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(h.bb("y").toInt(), 40);
  EXPECT_EQ(h.bb("z").toInt(), 70);  // a literal on a SubTree port
  EXPECT_EQ(h.bb("shared").toInt(), 2);
  EXPECT_TRUE(h.bb("secret").empty());  // not remapped: stays in the subtree
  EXPECT_TRUE(h.bb("_mine").empty());   // private keys are never autoremapped
}

TEST(Blackboard, AtKeysReachTheRootFromAnySubtree) {
  Harness h(R"(<SubTree ID="Inner"/>)", R"(<BehaviorTree ID="Inner"><SubTree ID="Deeper"/></BehaviorTree>
      <BehaviorTree ID="Deeper"><Script code="@flag := 'set in Deeper'"/></BehaviorTree>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(h.bb("flag").toString(), "set in Deeper");
}

TEST(Blackboard, PortsReadLiteralsEntriesDefaultsAndSameName) {
  BehaviorTreeFactory& f = testing::factory();
  (void)f;
  Harness h(
      R"(<Sequence><Script code="duration := 1"/><AsyncAction name="a" duration="{=}"/><AsyncAction name="b"/></Sequence>)");
  EXPECT_EQ(h.run(), S::SUCCESS);
  EXPECT_EQ(calls().running["a"], 1);  // duration 1 from the entry of the same name
  EXPECT_EQ(calls().running["b"], 2);  // the default, 2
}

TEST(PrePostConditions, SkipFailSucceedAndWhile) {
  Harness h(R"(<Sequence>
      <Count name="skipped" _skipIf="true"/>
      <Count name="forced" _successIf="true"/>
      <Script code="ran := 1" _onSuccess="ok := 1" _post="post := 1"/>
    </Sequence>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["skipped"], 0);
  EXPECT_EQ(calls().ticks["forced"], 0);
  EXPECT_EQ(h.bb("ok").toInt(), 1);
  EXPECT_EQ(h.bb("post").toInt(), 1);
  Harness f(
      R"(<Fallback><AlwaysSuccess _failureIf="true" _onFailure="failed := 1"/><Script code="second := 1"/></Fallback>)");
  EXPECT_EQ(f.tick(), S::SUCCESS);
  EXPECT_EQ(f.bb("failed").toInt(), 1);
  EXPECT_EQ(f.bb("second").toInt(), 1);
}

TEST(PrePostConditions, WhileHaltsARunningNodeAndOnHaltedRuns) {
  Harness h(R"(<AsyncAction name="w" duration="9" _while="go" _onHalted="halted := 1"/>)", "",
            inputs({{"go", Any(true)}}));
  EXPECT_EQ(h.tick(), S::RUNNING);
  h.tree.rootBlackboard()->set("go", Any(false));
  EXPECT_EQ(h.tick(), S::SKIPPED);
  EXPECT_EQ(calls().halted["w"], 1);
  EXPECT_EQ(h.bb("halted").toInt(), 1);
}

TEST(Tree, HaltTreeHaltsRunningNodesAndResetsAll) {
  Harness h(R"(<Parallel><AsyncAction name="a" duration="9"/><AsyncAction name="b" duration="9"/></Parallel>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  h.tree.haltTree();
  EXPECT_EQ(calls().halted["a"], 1);
  EXPECT_EQ(calls().halted["b"], 1);
  for (const auto& n : h.tree.nodes()) EXPECT_EQ(n->status(), S::IDLE);
}

TEST(Tree, AnExceptionInATickNamesTheNodeAndHaltsTheTree) {
  Harness h(
      R"(<Parallel><AsyncAction name="busy" duration="9"/><Sequence name="seq"><Thrower name="boom"/></Sequence></Parallel>)");
  try {
    h.tick();
    FAIL() << "expected NodeExecutionError";
  } catch (const NodeExecutionError& e) {
    EXPECT_EQ(e.path, "Main/Parallel/seq/boom");
    EXPECT_NE(std::string(e.what()).find("sensor exploded"), std::string::npos);
  }
  EXPECT_EQ(calls().halted["busy"], 1);
  for (const auto& n : h.tree.nodes()) EXPECT_EQ(n->status(), S::IDLE);
}

struct Pose {
  double x, y, yaw;
};

TEST(Ports, RegisteredConvertersForOwnTypes) {
  registerConverter<Pose>("Pose", [](const std::string& s) {
    Pose p{};
    if (std::sscanf(s.c_str(), "%lf;%lf;%lf", &p.x, &p.y, &p.yaw) != 3)
      throw RuntimeError("expected x;y;yaw, got '" + s + "'");
    return p;
  });
  BehaviorTreeFactory f;
  double seen = 0.0;
  f.registerSimpleAction("GoTo",
                         [&](TreeNode& n) {
                           seen = n.requireInput<Pose>("goal").y;
                           return NodeStatus::SUCCESS;
                         },
                         {InputPort<Pose>("goal")});
  SimClock clock;
  Tree t = f.createTreeFromText(
      R"(<root BTCPP_format="4"><BehaviorTree ID="M"><GoTo goal="1;2.5;0"/></BehaviorTree></root>)", "", nullptr,
      &clock);
  EXPECT_EQ(t.tickOnce(), S::SUCCESS);
  EXPECT_DOUBLE_EQ(seen, 2.5);
  EXPECT_THROW(
      f.createTreeFromText(R"(<root BTCPP_format="4"><BehaviorTree ID="M"><GoTo goal="1;2"/></BehaviorTree></root>)"),
      TreeLoadError);
}

}  // namespace
}  // namespace trolleybot::bt
