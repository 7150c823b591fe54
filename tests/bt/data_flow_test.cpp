// The load-time data-flow check: in the order a first tick reaches the
// nodes, every port reading "{key}" finds it written before (or in the
// blackboard the caller passed), and every SubTree remap names a key the
// subtree uses.

#include <gtest/gtest.h>

#include "bt/factory.h"
#include "common/clock.h"

namespace trolleybot::bt {
namespace {

using S = NodeStatus;

/// Test nodes: Select writes {target} and {target_kind}; NavigateTo reads
/// `goal`; Approach reads `target`, by default "{target}"; Bump reads and
/// writes `counter`.
BehaviorTreeFactory& factory() {
  static BehaviorTreeFactory f = [] {
    BehaviorTreeFactory g;
    g.registerSimpleAction("Select",
                           [](TreeNode& n) {
                             n.setOutput("target", Any("t1"));
                             n.setOutput("target_kind", Any("trolley"));
                             return S::SUCCESS;
                           },
                           {OutputPort<std::string>("target"), OutputPort<std::string>("target_kind")});
    g.registerSimpleAction("NavigateTo",
                           [](TreeNode& n) { return n.getInput<std::string>("goal") ? S::SUCCESS : S::FAILURE; },
                           {InputPort<std::string>("goal")});
    g.registerSimpleAction("Approach",
                           [](TreeNode& n) { return n.getInput<std::string>("target") ? S::SUCCESS : S::FAILURE; },
                           {InputPort<std::string>("target", "{target}", "the target to approach")});
    g.registerSimpleAction("Bump",
                           [](TreeNode& n) {
                             n.setOutput("counter", Any(n.requireInput<int>("counter") + 1));
                             return S::SUCCESS;
                           },
                           {BidirectionalPort<int>("counter")});
    return g;
  }();
  return f;
}

Tree load(const std::string& xml, Blackboard::Ptr bb = nullptr) {
  static SimClock clock;
  return factory().createTreeFromText(xml, "", std::move(bb), &clock, "flow.xml");
}

/// The error of loading `xml`, or "" when it loads.
std::string loadError(const std::string& xml, Blackboard::Ptr bb = nullptr) {
  try {
    load(xml, std::move(bb));
  } catch (const TreeLoadError& e) {
    return e.what();
  }
  return "";
}

std::string mainTree(const std::string& body, const std::string& more = "") {
  return "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n<BehaviorTree ID=\"Main\">\n<Sequence>\n" + body +
         "\n</Sequence>\n</BehaviorTree>\n" + more + "</root>\n";
}

TEST(DataFlow, APortReadingAnEntryNothingWroteIsALoadError) {
  EXPECT_EQ(loadError(mainTree("<Select target=\"{target}\" target_kind=\"{target_kind}\"/>\n"
                               "<NavigateTo goal=\"{goal}\"/>")),
            "flow.xml:5: Main/Sequence/NavigateTo: port 'goal' reads blackboard entry 'goal', which nothing writes "
            "before it (written: target, target_kind)");
  // A near miss gets a suggestion; with nothing written, says so.
  EXPECT_NE(loadError(mainTree("<Select target=\"{target}\"/>\n<NavigateTo goal=\"{traget}\"/>"))
                .find("(written: target; did you mean 'target'?)"),
            std::string::npos);
  EXPECT_NE(loadError(mainTree("<NavigateTo goal=\"{goal}\"/>")).find("(written: none)"), std::string::npos);
}

TEST(DataFlow, WrittenBeforeByAnOutputPortAScriptOrTheCaller) {
  EXPECT_EQ(loadError(mainTree("<Select target=\"{target}\"/>\n<NavigateTo goal=\"{target}\"/>")), "");
  EXPECT_EQ(loadError(mainTree("<Script code=\"goal := 'dock'\"/>\n<NavigateTo goal=\"{goal}\"/>")), "");
  EXPECT_EQ(loadError(mainTree("<AlwaysSuccess _onSuccess=\"goal := 'dock'\"/>\n<NavigateTo goal=\"{goal}\"/>")), "");
  EXPECT_EQ(loadError(mainTree("<SetBlackboard value=\"dock\" output_key=\"goal\"/>\n<NavigateTo goal=\"{goal}\"/>")),
            "");
  EXPECT_EQ(loadError(mainTree("<SetBlackboard value=\"dock\" output_key=\"{goal}\"/>\n<NavigateTo goal=\"{=}\"/>")),
            "");
  // A mission's inputs: the caller pre-fills the root blackboard.
  auto bb = Blackboard::create();
  bb->set("dock", Any("0;0;0"));
  Tree t = load(mainTree("<NavigateTo goal=\"{dock}\"/>"), bb);
  EXPECT_EQ(t.tickOnce(), S::SUCCESS);
}

TEST(DataFlow, OrderIsTheFirstTicks) {
  // Written after the read.
  EXPECT_NE(loadError(mainTree("<NavigateTo goal=\"{target}\"/>\n<Select target=\"{target}\"/>")).find("flow.xml:4:"),
            std::string::npos);
  // A node's own outputs and post-conditions come after its reads.
  EXPECT_NE(loadError(mainTree("<Bump counter=\"{n}\"/>")).find("port 'counter' reads blackboard entry 'n'"),
            std::string::npos);
  EXPECT_NE(loadError(mainTree("<NavigateTo goal=\"{g}\" _post=\"g := 1\"/>")).find("entry 'g'"), std::string::npos);
  // A pre-condition runs before the node; a parent's before its children.
  EXPECT_EQ(loadError(mainTree("<NavigateTo goal=\"{g}\" _skipIf=\"g := 'x'; false\"/>")), "");
  EXPECT_EQ(loadError(mainTree("<Sequence _skipIf=\"g := 'x'; false\"><NavigateTo goal=\"{g}\"/></Sequence>")), "");
  // Output ports need nothing before them; inout ports read first.
  EXPECT_EQ(loadError(mainTree("<Script code=\"n := 0\"/><Bump counter=\"{n}\"/><Bump counter=\"{n}\"/>")), "");
}

TEST(DataFlow, DefaultsThatNameAnEntryAreChecked) {
  EXPECT_EQ(loadError(mainTree("<Approach/>")),
            "flow.xml:4: Main/Sequence/Approach: port 'target' reads blackboard entry 'target', which nothing writes "
            "before it (written: none)");
  EXPECT_EQ(loadError(mainTree("<Select target=\"{target}\"/><Approach/>")), "");
  // Literal values read nothing; a script reads what it names and does not create.
  EXPECT_EQ(
      loadError(mainTree("<NavigateTo goal=\"1;2;0\"/><Script code=\"x := 1\"/><ScriptCondition code=\"x == 1\"/>")),
      "");
  EXPECT_EQ(loadError(mainTree("<ScriptCondition code=\"eror_code == 'no_path'\"/>")),
            "flow.xml:4: Main/Sequence/ScriptCondition: the script reads 'eror_code', which nothing writes before it "
            "(written: none)");
}

TEST(DataFlow, SetBlackboardReadsItsValue) {
  EXPECT_NE(loadError(mainTree("<SetBlackboard value=\"{missing}\" output_key=\"goal\"/>"))
                .find("port 'value' reads blackboard entry 'missing'"),
            std::string::npos);
}

const char* kCollect = R"(<BehaviorTree ID="Collect">
<Sequence>
<Approach target="{target}"/>
</Sequence>
</BehaviorTree>
)";

TEST(DataFlow, SubTreesReadThroughTheirRemaps) {
  EXPECT_EQ(loadError(mainTree("<Select target=\"{t}\"/>\n<SubTree ID=\"Collect\" target=\"{t}\"/>", kCollect)), "");
  // Remapped from an outer key nothing wrote: the caller's remap is blamed, on
  // its line, with the outer key (not the subtree's node and its own name).
  EXPECT_EQ(loadError(mainTree("<Select target=\"{t}\"/>\n<SubTree ID=\"Collect\" target=\"{u}\"/>", kCollect)),
            "flow.xml:5: Main/Sequence/Collect: remap 'target' reads blackboard entry 'u', which nothing writes "
            "before it (written: t; did you mean 't'?)");
  // A literal on a SubTree port is written.
  EXPECT_EQ(loadError(mainTree("<SubTree ID=\"Collect\" target=\"t7\"/>", kCollect)), "");
  // _autoremap sees the outer keys, through nested subtrees.
  const std::string nested =
      std::string(kCollect) +
      "<BehaviorTree ID=\"Outer\"><SubTree ID=\"Collect\" _autoremap=\"true\"/></BehaviorTree>\n";
  EXPECT_EQ(loadError(mainTree("<Select target=\"{target}\"/>\n<SubTree ID=\"Outer\" _autoremap=\"true\"/>", nested)),
            "");
  EXPECT_NE(loadError(mainTree("<SubTree ID=\"Outer\" _autoremap=\"true\"/>", nested)).find("entry 'target'"),
            std::string::npos);
  // Without a remap the subtree's keys are its own.
  EXPECT_NE(loadError(mainTree("<Select target=\"{target}\"/>\n<SubTree ID=\"Collect\"/>", kCollect))
                .find("Main/Sequence/Collect/Sequence/Approach: port 'target'"),
            std::string::npos);
  // A subtree's writes reach the outer tree through its remaps and @keys.
  const std::string writer =
      "<BehaviorTree ID=\"Pick\"><Sequence><Select target=\"{picked}\"/><Script code=\"@kind := 'x'\"/>"
      "</Sequence></BehaviorTree>\n";
  EXPECT_EQ(loadError(mainTree("<SubTree ID=\"Pick\" picked=\"{t}\"/>\n<NavigateTo goal=\"{t}\"/>\n"
                               "<NavigateTo goal=\"{kind}\"/>",
                               writer)),
            "");
}

TEST(DataFlow, ARemapTheSubTreeDoesNotUseIsALoadError) {
  const std::string msg =
      loadError(mainTree("<Select target=\"{t}\"/>\n<SubTree ID=\"Collect\" targte=\"{t}\"/>", kCollect));
  // The remap first, then what its absence leaves unwritten inside.
  EXPECT_EQ(msg,
            "flow.xml:5: Main/Sequence/Collect: remap 'targte' is not a port of SubTree 'Collect' (its keys: target; "
            "did you mean 'target'?)\n"
            "flow.xml:10: Main/Sequence/Collect/Sequence/Approach: port 'target' reads blackboard entry 'target', "
            "which nothing writes before it (written: none)");
  try {
    load(mainTree("<Select target=\"{t}\"/>\n<SubTree ID=\"Collect\" targte=\"{t}\"/>", kCollect));
  } catch (const TreeLoadError& e) {
    EXPECT_EQ(e.line, 5);
    EXPECT_EQ(e.node_path, "Main/Sequence/Collect");
    ASSERT_EQ(e.defects.size(), 2u);
    EXPECT_EQ(e.defects[1].rfind("flow.xml:10: ", 0), 0u) << e.defects[1];
  }
  // A key used only by a script is a key of the subtree; _autoremap takes
  // whatever it is given.
  const std::string scripted = "<BehaviorTree ID=\"Count\"><Script code=\"n := n + 1\"/></BehaviorTree>\n";
  EXPECT_EQ(loadError(mainTree("<Script code=\"x := 1\"/>\n<SubTree ID=\"Count\" n=\"{x}\"/>", scripted)), "");
  EXPECT_EQ(
      loadError(mainTree("<Script code=\"x := 1\"/>\n<SubTree ID=\"Count\" m=\"{x}\" _autoremap=\"true\"/>", scripted)),
      "");
  EXPECT_NE(loadError(mainTree("<SubTree ID=\"Count\" speed=\"1\"/>", scripted))
                .find("remap 'speed' is not a port of SubTree 'Count' (its keys: n)"),
            std::string::npos);
  const std::string empty = "<BehaviorTree ID=\"Nothing\"><AlwaysSuccess/></BehaviorTree>\n";
  EXPECT_NE(loadError(mainTree("<SubTree ID=\"Nothing\" m=\"1\"/>", empty)).find("(it uses no blackboard entry)"),
            std::string::npos);
}

TEST(DataFlow, EveryDefectIsReported) {
  try {
    load(mainTree("<NavigateTo goal=\"{a}\"/>\n<NavigateTo goal=\"{b}\"/>"));
    FAIL() << "loaded";
  } catch (const TreeLoadError& e) {
    ASSERT_EQ(e.defects.size(), 2u) << e.what();
    EXPECT_EQ(e.line, 4);
    EXPECT_NE(e.defects[0].find("flow.xml:4: Main/Sequence/NavigateTo: port 'goal' reads blackboard entry 'a'"),
              std::string::npos);
    EXPECT_NE(e.defects[1].find("flow.xml:5: Main/Sequence/NavigateTo: port 'goal' reads blackboard entry 'b'"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace trolleybot::bt
