// TargetExplored: the frontier target is explored (no frontier cell within
// selection.frontier_done_radius of it) — what ends a drive to it.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class TargetExplored : public bt::ConditionNode, WithContext {
 public:
  TargetExplored(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<skills::Target>("target", "{target}", "a frontier target")};
  }
  NodeStatus tick() override {
    const NodeServices& c = ctx(*this);
    const skills::Target t = targetInput(*this);
    if (t.kind != skills::TargetKind::kFrontier) return NodeStatus::FAILURE;
    return c.frontierNear(t.point, c.skills.selection.frontier_done_radius) ? NodeStatus::FAILURE : NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerTargetExplored(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<TargetExplored>(f, "TargetExplored", bt::NodeType::CONDITION,
                          "the frontier target is explored (no frontier near it)", c);
}

}  // namespace trolleybot::nodes
