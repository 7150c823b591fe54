// Enumerated ports: a literal value the port does not allow is a load error
// with its file and line; a value from the blackboard is checked when read.

#include <gtest/gtest.h>

#include "bt/factory.h"
#include "common/clock.h"

namespace trolleybot::bt {
namespace {

using S = NodeStatus;

const std::vector<std::string> kKinds{"frontier", "proposal", "trolley"};

/// A test node with an enumerated port and a list port; it copies what it
/// read to {seen_kind} and {seen_kinds}.
BehaviorTreeFactory& factory() {
  static BehaviorTreeFactory f = [] {
    BehaviorTreeFactory g;
    g.registerSimpleAction("PickKind",
                           [](TreeNode& n) {
                             n.setOutput("seen_kind", Any(n.requireInput<std::string>("kind")));
                             n.setOutput("seen_kinds", Any(n.requireInput<std::string>("kinds")));
                             return S::SUCCESS;
                           },
                           {EnumInputPort("kind", kKinds, std::nullopt, "the kind to pick"),
                            EnumListInputPort("kinds", kKinds, "frontier,proposal,trolley", "the kinds to consider"),
                            OutputPort<std::string>("seen_kind"), OutputPort<std::string>("seen_kinds")});
    return g;
  }();
  return f;
}

std::string wrap(const std::string& body) {
  return "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"Main\">\n<Sequence>\n" + body +
         "\n</Sequence>\n</BehaviorTree>\n</root>\n";
}

std::string loadError(const std::string& body) {
  try {
    factory().createTreeFromText(wrap(body), "", nullptr, nullptr, "kinds.xml");
  } catch (const TreeLoadError& e) {
    EXPECT_EQ(e.line, 4) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no load error for " << body;
  return "";
}

TEST(EnumPorts, AllowedLiteralsLoadAndReadAsStrings) {
  SimClock clock;
  Tree t = factory().createTreeFromText(
      wrap(R"(<PickKind kind="proposal" kinds="frontier,trolley" seen_kind="{k}" seen_kinds="{ks}"/>)"), "", nullptr,
      &clock);
  EXPECT_EQ(t.tickOnce(), S::SUCCESS);
  EXPECT_EQ(t.rootBlackboard()->get("k")->toString(), "proposal");
  EXPECT_EQ(t.rootBlackboard()->get("ks")->toString(), "frontier,trolley");
  // The list's default, every kind.
  Tree d = factory().createTreeFromText(wrap(R"(<PickKind kind="trolley" seen_kinds="{ks}"/>)"), "", nullptr, &clock);
  EXPECT_EQ(d.tickOnce(), S::SUCCESS);
  EXPECT_EQ(d.rootBlackboard()->get("ks")->toString(), "frontier,proposal,trolley");
}

TEST(EnumPorts, ALiteralNotAllowedIsALoadErrorWithASuggestion) {
  EXPECT_EQ(loadError(R"(<PickKind kind="fronteir"/>)"),
            "kinds.xml:4: Main/Sequence/PickKind: port 'kind': 'fronteir' is not one of frontier | proposal | trolley "
            "(did you mean 'frontier'?)");
  // Far from every allowed value: no suggestion.
  EXPECT_EQ(loadError(R"(<PickKind kind="elephant"/>)"),
            "kinds.xml:4: Main/Sequence/PickKind: port 'kind': 'elephant' is not one of frontier | proposal | trolley");
  // Case matters, as in the nodes that compare the strings.
  EXPECT_NE(loadError(R"(<PickKind kind="Frontier"/>)").find("did you mean 'frontier'"), std::string::npos);
}

TEST(EnumPorts, AListIsCheckedItemByItem) {
  EXPECT_EQ(loadError(R"(<PickKind kind="trolley" kinds="frontier,trolly"/>)"),
            "kinds.xml:4: Main/Sequence/PickKind: port 'kinds': 'trolly' is not one of frontier | proposal | trolley "
            "(did you mean 'trolley'?)");
  EXPECT_NE(loadError(R"(<PickKind kind="trolley" kinds="frontier,"/>)").find("port 'kinds': '' is not one of"),
            std::string::npos);
  EXPECT_NE(loadError(R"(<PickKind kind="trolley" kinds="frontier, proposal"/>)").find("' proposal' is not one of"),
            std::string::npos);
  // A single enum port takes one value, not a list.
  EXPECT_NE(loadError(R"(<PickKind kind="frontier,proposal"/>)").find("'frontier,proposal' is not one of"),
            std::string::npos);
}

TEST(EnumPorts, ABlackboardValueIsCheckedWhenRead) {
  SimClock clock;
  auto bb = Blackboard::create();
  bb->set("wanted", Any("trolley"));
  Tree t =
      factory().createTreeFromText(wrap(R"(<PickKind kind="{wanted}" seen_kind="{k}"/>)"), "", bb, &clock, "kinds.xml");
  EXPECT_EQ(t.tickOnce(), S::SUCCESS);
  EXPECT_EQ(bb->get("k")->toString(), "trolley");
  bb->set("wanted", Any("trolly"));
  try {
    t.tickOnce();
    FAIL() << "a value the port does not allow was read";
  } catch (const NodeExecutionError& e) {
    EXPECT_EQ(e.path, "Main/Sequence/PickKind");
    EXPECT_NE(std::string(e.what()).find("port 'kind': 'trolly' is not one of frontier | proposal | trolley (did you "
                                         "mean 'trolley'?) (from blackboard entry 'wanted')"),
              std::string::npos)
        << e.what();
  }
}

TEST(EnumPorts, DefaultsMustBeAllowed) {
  EXPECT_THROW(EnumInputPort("kind", kKinds, "fronteir"), LogicError);
  EXPECT_THROW(EnumListInputPort("kinds", kKinds, "frontier,elephant"), LogicError);
  EXPECT_THROW(EnumInputPort("kind", {}), LogicError);
  EXPECT_NO_THROW(EnumInputPort("kind", kKinds, "{kind}"));  // checked when read
  const auto p = EnumListInputPort("kinds", kKinds, "frontier", "what to consider");
  EXPECT_EQ(p.first, "kinds");
  EXPECT_EQ(p.second.direction, PortDirection::INPUT);
  EXPECT_EQ(p.second.type_name, "std::string");
  EXPECT_EQ(p.second.allowed_values, kKinds);
  EXPECT_TRUE(p.second.allowed_list);
  EXPECT_EQ(p.second.default_value, std::optional<std::string>("frontier"));
}

TEST(EnumPorts, TheModelListsTheAllowedValues) {
  const std::string xml = factory().treeNodesModelXml(false);
  EXPECT_NE(xml.find("<input_port name=\"kind\" type=\"std::string\">the kind to pick (one of: frontier | proposal | "
                     "trolley)</input_port>"),
            std::string::npos)
      << xml;
  EXPECT_NE(xml.find("the kinds to consider (comma-separated, each one of: frontier | proposal | trolley)"),
            std::string::npos)
      << xml;
}

}  // namespace
}  // namespace trolleybot::bt
