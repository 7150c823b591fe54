// XML loading: formats, includes, models, and every load-time error naming
// the file, the line, the node path and what was expected.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bt/loggers.h"
#include "bt_test_util.h"
#include "tests/support/temp_dir.h"

namespace trolleybot::bt {
namespace {

using S = NodeStatus;

std::string loadError(const std::string& xml) {
  try {
    testing::factory().createTreeFromText(xml, "", nullptr, nullptr, "bad.xml");
  } catch (const TreeLoadError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no load error for:\n" << xml;
  return "";
}

std::string wrap(const std::string& body) {
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n" + body + "\n</BehaviorTree>\n</root>\n";
}

void expectAll(const std::string& msg, std::initializer_list<const char*> parts) {
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
}

TEST(XmlErrors, SyntaxError) {
  expectAll(loadError("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"M\">\n<Sequence>\n</root>"),
            {"bad.xml:", "XML syntax error"});
}

TEST(XmlErrors, UnknownNodeWithSuggestion) {
  expectAll(loadError(wrap("<Sequence>\n<Sequnce/>\n</Sequence>")),
            {"bad.xml:4", "Main/Sequence/Sequnce", "unknown node type 'Sequnce'", "did you mean 'Sequence'"});
}

TEST(XmlErrors, MissingRequiredPort) {
  expectAll(loadError(wrap("<Sequence>\n<Timeout>\n<AlwaysSuccess/>\n</Timeout>\n</Sequence>")),
            {"bad.xml:4", "Main/Sequence/Timeout", "missing required port 'msec'"});
}

TEST(XmlErrors, UnknownPortAndUnconvertibleValue) {
  expectAll(loadError(wrap("<Repeat num_cycle=\"3\"><AlwaysSuccess/></Repeat>")),
            {"bad.xml:3", "has no port 'num_cycle'", "did you mean 'num_cycles'"});
  expectAll(loadError(wrap("<Sleep msec=\"soon\"/>")), {"bad.xml:3", "Main/Sleep", "port 'msec' expects unsigned int"});
  expectAll(loadError(wrap("<RunOnce then_skip=\"maybe\"><AlwaysSuccess/></RunOnce>")), {"then_skip", "bool"});
  expectAll(loadError(wrap("<Precondition if=\"true\" else=\"PERHAPS\"><AlwaysSuccess/></Precondition>")),
            {"else", "NodeStatus"});
}

TEST(XmlErrors, WrongNumberOfChildren) {
  expectAll(loadError(wrap("<Inverter>\n<AlwaysSuccess/>\n<AlwaysSuccess/>\n</Inverter>")),
            {"bad.xml:3", "'Inverter' needs 1 child, it has 2"});
  expectAll(loadError(wrap("<IfThenElse><AlwaysSuccess/></IfThenElse>")),
            {"'IfThenElse' needs 2 to 3 children, it has 1"});
  expectAll(loadError(wrap("<Sequence/>")), {"'Sequence' needs at least 1 children, it has 0"});
  expectAll(loadError(wrap("<AlwaysSuccess><AlwaysSuccess/></AlwaysSuccess>")), {"needs 0 children"});
  expectAll(loadError(wrap("<Switch2 variable=\"a\" case_1=\"1\" case_2=\"2\"><AlwaysSuccess/></Switch2>")),
            {"'Switch2' needs 3 children"});
}

TEST(XmlErrors, UnknownAndRecursiveSubTrees) {
  expectAll(loadError(wrap("<SubTree ID=\"Mian\"/>")), {"unknown SubTree 'Mian'", "did you mean 'Main'"});
  expectAll(loadError("<root BTCPP_format=\"4\" main_tree_to_execute=\"A\">\n<BehaviorTree ID=\"A\"><SubTree "
                      "ID=\"B\"/></BehaviorTree>\n"
                      "<BehaviorTree ID=\"B\">\n<Sequence><SubTree ID=\"A\"/></Sequence></BehaviorTree>\n</root>"),
            {"bad.xml:4", "recursive SubTree: A -> B -> A"});
}

TEST(XmlErrors, ScriptSyntaxErrorsAtLoad) {
  expectAll(loadError(wrap("<Sequence>\n<Script code=\"x := (1 +\"/>\n</Sequence>")),
            {"bad.xml:4", "Main/Sequence/Script", "column"});
  expectAll(loadError(wrap("<AlwaysSuccess _skipIf=\"a ==\"/>")), {"bad.xml:3", "_skipIf"});
}

TEST(XmlErrors, FormatMainTreeAndKinds) {
  expectAll(loadError("<root BTCPP_format=\"3\"><BehaviorTree ID=\"M\"><AlwaysSuccess/></BehaviorTree></root>"),
            {"BTCPP_format=\"3\" is not supported"});
  expectAll(loadError("<root BTCPP_format=\"4\"><BehaviorTree ID=\"A\"><AlwaysSuccess/></BehaviorTree>"
                      "<BehaviorTree ID=\"B\"><AlwaysSuccess/></BehaviorTree></root>"),
            {"several <BehaviorTree>s"});
  expectAll(loadError(wrap("<Action ID=\"Sequence\"><AlwaysSuccess/></Action>")),
            {"'Sequence' is a Control, not an Action"});
  expectAll(loadError(wrap("<Action ID=\"Nope\"/>")), {"unknown node type 'Nope'"});
}

TEST(XmlLoading, ExplicitAndCompactFormsAreTheSame) {
  SimClock clock;
  Tree explicit_form = testing::factory().createTreeFromText(
      wrap("<Control ID=\"Sequence\"><Action ID=\"Script\" code=\"a := 1\"/><Condition ID=\"ScriptCondition\" code=\"a "
           "== 1\"/>"
           "<Decorator ID=\"Inverter\"><Action ID=\"AlwaysFailure\"/></Decorator></Control>"),
      "", nullptr, &clock);
  Tree compact_form =
      testing::factory().createTreeFromText(wrap("<Sequence><Script code=\"a := 1\"/><ScriptCondition code=\"a == "
                                                 "1\"/><Inverter><AlwaysFailure/></Inverter></Sequence>"),
                                            "", nullptr, &clock);
  // The same nodes, in the same places, with the same ports.
  ASSERT_EQ(explicit_form.nodes().size(), compact_form.nodes().size());
  for (size_t i = 0; i < explicit_form.nodes().size(); ++i) {
    const TreeNode& a = *explicit_form.nodes()[i];
    const TreeNode& b = *compact_form.nodes()[i];
    EXPECT_EQ(a.registrationID(), b.registrationID());
    EXPECT_EQ(a.fullPath(), b.fullPath());
    EXPECT_EQ(a.type(), b.type());
    EXPECT_EQ(a.config().ports, b.config().ports);
  }
  EXPECT_EQ(explicit_form.tickOnce(), S::SUCCESS);
  EXPECT_EQ(compact_form.tickOnce(), S::SUCCESS);
  EXPECT_EQ(explicit_form.rootBlackboard()->get("a")->toInt(), 1);
  EXPECT_EQ(compact_form.rootBlackboard()->get("a")->toInt(), 1);
}

TEST(TreeLifetime, ATreeOutlivesItsFactory) {
  SimClock clock;
  Tree tree;
  const PortsList* factory_ports = nullptr;
  {
    BehaviorTreeFactory factory;
    factory_ports = &factory.manifests().at("Repeat").ports;
    tree = factory.createTreeFromText(
        wrap("<RunOnce><Repeat num_cycles=\"2\"><Script code=\"a := 1\"/></Repeat></RunOnce>"), "", nullptr, &clock);
  }
  // The nodes read their ports' manifests (RunOnce's then_skip default) from
  // memory the tree owns, not from the destroyed factory.
  for (const auto& n : tree.nodes()) {
    ASSERT_NE(n->config().manifest, nullptr);
    EXPECT_NE(n->config().manifest, factory_ports);
  }
  NodeStatus s = tree.tickOnce();
  for (int i = 0; i < 10 && s == S::RUNNING; ++i) s = tree.tickOnce();  // Repeat hands back the flow once
  EXPECT_EQ(s, S::SUCCESS);
  EXPECT_EQ(tree.tickOnce(), S::SKIPPED);  // RunOnce's then_skip defaults to true
}

TEST(XmlErrors, DeepInputIsALoadErrorNotAStackOverflow) {
  // A chain of 4000 SubTrees.
  std::string xml = "<root BTCPP_format=\"4\" main_tree_to_execute=\"T0\">";
  for (int i = 0; i < 4000; ++i)
    xml += "<BehaviorTree ID=\"T" + std::to_string(i) + "\"><SubTree ID=\"T" + std::to_string(i + 1) +
           "\"/></BehaviorTree>";
  xml += "<BehaviorTree ID=\"T4000\"><AlwaysSuccess/></BehaviorTree></root>";
  expectAll(loadError(xml), {"nests deeper than 256 levels"});
  // 300 nested Inverters.
  std::string deep;
  for (int i = 0; i < 300; ++i) deep += "<Inverter>";
  deep += "<AlwaysSuccess/>";
  for (int i = 0; i < 300; ++i) deep += "</Inverter>";
  expectAll(loadError(wrap(deep)), {"bad.xml:", "nest too deeply"});
  // Scripts: 10 000 parentheses, 200 000 '!', a 100 000-term sum.
  expectAll(loadError(wrap("<Script code=\"" + std::string(10000, '(') + "1" + std::string(10000, ')') + "\"/>")),
            {"nests deeper than 256 levels"});
  expectAll(loadError(wrap("<Script code=\"" + std::string(200000, '!') + "true\"/>")),
            {"nests deeper than 256 levels"});
  std::string sum = "1";
  for (int i = 0; i < 100000; ++i) sum += "+1";
  expectAll(loadError(wrap("<Script code=\"" + sum + "\"/>")), {"nests deeper than 256 levels"});
  // Within the bounds, deep input still loads and runs.
  SimClock clock;
  std::string ok = "x := " + std::string(200, '(') + "1" + std::string(200, ')');
  Tree t = testing::factory().createTreeFromText(wrap("<Script code=\"" + ok + "\"/>"), "", nullptr, &clock);
  EXPECT_EQ(t.tickOnce(), S::SUCCESS);
}

TEST(XmlErrors, ImpossibleLiteralPortsAreLoadErrors) {
  expectAll(loadError(wrap("<RateController hz=\"0\"><AlwaysSuccess/></RateController>")),
            {"bad.xml:3", "RateController", "hz must be a positive rate, got 0"});
  expectAll(loadError(wrap("<Parallel success_count=\"5\"><AlwaysSuccess/></Parallel>")),
            {"bad.xml:3", "success_count=5 cannot be reached with 1 child"});
  expectAll(loadError(wrap("<Parallel failure_count=\"3\"><AlwaysSuccess/><AlwaysSuccess/></Parallel>")),
            {"failure_count=3 cannot be reached with 2 children"});
  expectAll(loadError(wrap("<Repeat num_cycles=\"-2\"><AlwaysSuccess/></Repeat>")), {"num_cycles must be -1"});
  expectAll(loadError(wrap("<RetryUntilSuccessful num_attempts=\"-3\"><AlwaysSuccess/></RetryUntilSuccessful>")),
            {"num_attempts must be -1"});
  expectAll(loadError(wrap("<RecoveryNode number_of_retries=\"-1\"><AlwaysSuccess/><AlwaysSuccess/></RecoveryNode>")),
            {"number_of_retries must be at least 0"});
  // Blackboard ports are checked when ticked, not at load.
  SimClock clock;
  auto bb = Blackboard::create();
  bb->set("rate", Any(0.0));
  EXPECT_NO_THROW(testing::factory().createTreeFromText(
      wrap("<RateController hz=\"{rate}\"><AlwaysSuccess/></RateController>"), "", bb, &clock));
}

TEST(XmlErrors, SyntaxErrorsInOurWords) {
  const std::string msg = loadError("<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"M\">\n<Sequence>\n</root>");
  expectAll(msg, {"bad.xml:", "XML syntax error: a closing tag does not match"});
  EXPECT_EQ(msg.find("XML_ERROR"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("ErrorID"), std::string::npos) << msg;
}

class IncludeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.path();
    std::filesystem::create_directories(dir_ / "subtrees");
  }
  void write(const std::string& rel, const std::string& text) { std::ofstream(dir_ / rel) << text; }
  testsupport::TempDir tmp_;
  std::filesystem::path dir_;
};

TEST_F(IncludeFiles, IncludesAreRelativeToTheIncludingFile) {
  write("main.xml",
        "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">\n<include path=\"subtrees/a.xml\"/>\n"
        "<BehaviorTree ID=\"Main\"><SubTree ID=\"A\"/></BehaviorTree></root>");
  write("subtrees/a.xml",
        "<root BTCPP_format=\"4\"><include path=\"b.xml\"/><BehaviorTree ID=\"A\"><SubTree "
        "ID=\"B\"/></BehaviorTree></root>");
  write("subtrees/b.xml",
        "<root BTCPP_format=\"4\"><BehaviorTree ID=\"B\"><Script code=\"@deep := 1\"/></BehaviorTree></root>");
  SimClock clock;
  Tree t = testing::factory().createTreeFromFile((dir_ / "main.xml").string(), "", nullptr, &clock);
  EXPECT_EQ(t.tickOnce(), S::SUCCESS);
  EXPECT_EQ(t.rootBlackboard()->get("deep")->toInt(), 1);
}

TEST_F(IncludeFiles, IncludeCyclesAndMissingFilesAreErrors) {
  write("a.xml",
        "<root BTCPP_format=\"4\">\n<include path=\"b.xml\"/>\n<BehaviorTree "
        "ID=\"A\"><AlwaysSuccess/></BehaviorTree></root>");
  write("b.xml", "<root BTCPP_format=\"4\">\n\n<include path=\"a.xml\"/></root>");
  try {
    testing::factory().createTreeFromFile((dir_ / "a.xml").string());
    FAIL();
  } catch (const TreeLoadError& e) {
    expectAll(e.what(), {"b.xml:3", "include cycle"});
  }
  write("c.xml",
        "<root BTCPP_format=\"4\"><include path=\"nope.xml\"/><BehaviorTree "
        "ID=\"A\"><AlwaysSuccess/></BehaviorTree></root>");
  EXPECT_THROW(testing::factory().createTreeFromFile((dir_ / "c.xml").string()), TreeLoadError);
  EXPECT_THROW(testing::factory().createTreeFromFile((dir_ / "missing.xml").string()), TreeLoadError);
}

TEST(Models, PaletteListsEveryNodeWithItsPorts) {
  const std::string xml = testing::factory().treeNodesModelXml(true);
  for (const char* id : {"Sequence",
                         "SequenceWithMemory",
                         "ReactiveSequence",
                         "Fallback",
                         "ReactiveFallback",
                         "Parallel",
                         "ParallelAll",
                         "IfThenElse",
                         "WhileDoElse",
                         "Switch2",
                         "Switch6",
                         "Inverter",
                         "ForceSuccess",
                         "ForceFailure",
                         "Repeat",
                         "RetryUntilSuccessful",
                         "KeepRunningUntilFailure",
                         "Timeout",
                         "Delay",
                         "RunOnce",
                         "Precondition",
                         "AlwaysSuccess",
                         "AlwaysFailure",
                         "Script",
                         "ScriptCondition",
                         "SetBlackboard",
                         "Sleep",
                         "RecoveryNode",
                         "PipelineSequence",
                         "RateController",
                         "RoundRobin",
                         "AsyncAction"})
    EXPECT_NE(xml.find(std::string("ID=\"") + id + "\""), std::string::npos) << id;
  expectAll(xml, {"<TreeNodesModel>", "<input_port name=\"num_cycles\" type=\"int\"",
                  "name=\"success_count\" type=\"int\" default=\"-1\"", "<inout_port name=\"output_key\"",
                  "<Decorator ID=\"Timeout\"", "<Control ID=\"Parallel\""});
}

TEST(FileLogger2, RoundTripOfTheBtlogFormat) {
  const testsupport::TempDir tmp;
  const std::string path = tmp.file("test.btlog");
  testing::Harness h(
      R"(<Sequence><Script code="a := 1"/><AsyncAction name="wait" duration="2"/><SubTree ID="Sub"/></Sequence>)",
      R"(<BehaviorTree ID="Sub"><AlwaysSuccess/></BehaviorTree>)");
  std::vector<std::tuple<double, uint16_t, NodeStatus>> seen;
  h.tree.subscribe([&](double t, const TreeNode& n, NodeStatus, NodeStatus next) {
    seen.push_back({t, n.UID(), next});
  });
  {
    FileLogger2 log(h.tree, path);
    EXPECT_EQ(h.run(), NodeStatus::SUCCESS);
  }
  const BtLog log = readBtLog(path);
  expectAll(log.xml, {"BTCPP_format=\"4\"", "<BehaviorTree ID=\"Main\" _fullpath=\"\"", "<SubTree",
                      "_fullpath=\"Main/Sequence/Sub\"", "<BehaviorTree ID=\"Sub\" _fullpath=\"Main/Sequence/Sub\"",
                      "_uid=\"1\"", "<TreeNodesModel>"});
  EXPECT_GT(log.first_timestamp_us, 1600000000LL * 1000000LL);  // µs since the epoch, after 2020
  ASSERT_EQ(log.transitions.size(), seen.size());
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(log.transitions[i].uid, std::get<1>(seen[i]));
    EXPECT_EQ(log.transitions[i].status, std::get<2>(seen[i]));
    EXPECT_EQ(log.transitions[i].offset_us, static_cast<uint64_t>(std::llround(std::get<0>(seen[i]) * 1e6)));
  }
  // Every uid in the log is a node of the tree.
  for (const auto& t : log.transitions) {
    bool known = false;
    for (const auto& n : h.tree.nodes()) known |= n->UID() == t.uid;
    EXPECT_TRUE(known);
  }
  // Simulated time: the async action finished 20 ms after the start.
  EXPECT_EQ(log.transitions.back().offset_us, 20000u);
  std::filesystem::remove(path);
}

TEST(FileLogger2, RejectsMalformedFiles) {
  const testsupport::TempDir tmp;
  const std::string path = tmp.file("bad.btlog");
  std::ofstream(path) << "not a log";
  EXPECT_THROW(readBtLog(path), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace trolleybot::bt
