// TrolleyConfirmed: the proposal or trolley target is a trolley.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class TrolleyConfirmed : public bt::ConditionNode, WithContext {
 public:
  TrolleyConfirmed(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<skills::Target>("target", "{target}", "a proposal or trolley target")};
  }
  NodeStatus tick() override {
    const NodeServices& c = ctx(*this);
    const skills::Target t = targetInput(*this);
    if (t.kind == skills::TargetKind::kTrolley) return NodeStatus::SUCCESS;
    for (const auto& p : c.mapper.map().proposals)
      if (p.id == t.id)
        return p.state == world_model::ProposalState::kTrolley ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
    return NodeStatus::FAILURE;
  }
};

}  // namespace

void registerTrolleyConfirmed(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<TrolleyConfirmed>(f, "TrolleyConfirmed", bt::NodeType::CONDITION, "the target is a confirmed trolley", c);
}

}  // namespace trolleybot::nodes
