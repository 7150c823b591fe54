// ExplorationComplete: no open frontier (inside the exploration area, not
// given up), pending proposal or confirmed trolley is left, and the gripper
// is empty.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class ExplorationComplete : public bt::ConditionNode, WithContext {
 public:
  ExplorationComplete(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() { return {}; }
  NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    if (c.explorationFinished()) return NodeStatus::SUCCESS;
    // What is left, in the events (once while it stays the same).
    const std::string why = "not complete: " + std::to_string(c.openFrontiers()) + " open frontiers, " +
                            std::to_string(c.pendingProposals()) + " pending proposals, " +
                            std::to_string(c.trolleysLeft()) + " trolleys left" + (c.holding() ? ", one held" : "");
    if (why != last_) c.log(why);
    last_ = why;
    return NodeStatus::FAILURE;
  }

 private:
  std::string last_;
};

}  // namespace

void registerExplorationComplete(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ExplorationComplete>(f, "ExplorationComplete", bt::NodeType::CONDITION,
                               "no open frontier, pending proposal or confirmed trolley is left", c);
}

}  // namespace trolleybot::nodes
