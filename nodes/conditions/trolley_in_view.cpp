// TrolleyInView: the camera sees a confirmed trolley not yet collected, and
// the gripper is empty (a trolley put off until later does not count).

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class TrolleyInView : public bt::ConditionNode, WithContext {
 public:
  TrolleyInView(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() { return {}; }
  NodeStatus tick() override {
    const NodeServices& c = ctx(*this);
    return !c.holding() && !c.trolleys_in_view.empty() ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

}  // namespace

void registerTrolleyInView(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<TrolleyInView>(f, "TrolleyInView", bt::NodeType::CONDITION,
                         "the camera sees a confirmed trolley not yet collected (and the gripper is empty)", c);
}

}  // namespace trolleybot::nodes
