// IsHolding: a trolley is in the gripper.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class IsHolding : public bt::ConditionNode, WithContext {
 public:
  IsHolding(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() { return {}; }
  NodeStatus tick() override { return ctx(*this).holding() ? NodeStatus::SUCCESS : NodeStatus::FAILURE; }
};

}  // namespace

void registerIsHolding(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<IsHolding>(f, "IsHolding", bt::NodeType::CONDITION, "a trolley is in the gripper", c);
}

}  // namespace trolleybot::nodes
