// ExplorationComplete: no open frontier (inside the exploration area, not
// given up), pending proposal or confirmed trolley is left, and the gripper
// is empty.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class ExplorationComplete : public bt::ConditionNode, WithContext {
 public:
  ExplorationComplete(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() { return {}; }
  NodeStatus tick() override { return ctx(*this).explorationFinished() ? NodeStatus::SUCCESS : NodeStatus::FAILURE; }
};

}  // namespace

void registerExplorationComplete(bt::BehaviorTreeFactory& f, MissionContext* c) {
  addNode<ExplorationComplete>(f, "ExplorationComplete", bt::NodeType::CONDITION,
                               "no open frontier, pending proposal or confirmed trolley is left", c);
}

}  // namespace trolleybot::nodes
