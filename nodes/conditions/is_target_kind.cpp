// IsTargetKind: SUCCESS when the kind SelectNextTarget gave is `kind`.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class IsTargetKind : public bt::ConditionNode {
 public:
  IsTargetKind(const std::string& name, const bt::NodeConfig& config, const ServicesPtr&)
      : ConditionNode(name, config) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<std::string>("target_kind", "{target_kind}", "the kind SelectNextTarget gave"),
            bt::EnumInputPort("kind", {"frontier", "proposal", "trolley"}, std::nullopt, "the kind to match")};
  }
  NodeStatus tick() override {
    const std::string want = requireInput<std::string>("kind");
    skills::TargetKind k;
    if (!skills::parseTargetKind(want, &k) || k == skills::TargetKind::kNone)
      throw bt::RuntimeError("kind '" + want + "' is not frontier, proposal or trolley");
    return requireInput<std::string>("target_kind") == want ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

}  // namespace

void registerIsTargetKind(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<IsTargetKind>(f, "IsTargetKind", bt::NodeType::CONDITION, "SUCCESS when target_kind is kind", c);
}

}  // namespace trolleybot::nodes
