// TrolleySlipped: the target trolley slipped out of the gripper on its way
// to the dock (the executive noticed the gripper empty and put it down where
// it fell, a seen trolley again). SUCCESS once per slip, up to max_slips
// times: the cycle ends and the next selection goes back for it. FAILURE
// otherwise (no slip, or too many: the trolley's reason says so).

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class TrolleySlipped : public bt::ConditionNode, WithContext {
 public:
  TrolleySlipped(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<skills::Target>("target", "{target}", "the trolley target being collected"),
            bt::InputPort<int>("max_slips", "3", "slips of one trolley gone back for; one more and it is failed")};
  }
  NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    const skills::Target t = targetInput(*this);
    skills::KnownTrolley* k = t.kind == skills::TargetKind::kTrolley ? c.trolleys.find(t.id) : nullptr;
    if (!k || !k->slipped) return NodeStatus::FAILURE;
    k->slipped = false;
    int most = 3;
    if (auto v = getInput<int>("max_slips")) most = *v;
    if (k->slips > most) {
      k->reason = "slipped out of the gripper " + std::to_string(k->slips) + " times";
      return NodeStatus::FAILURE;
    }
    return NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerTrolleySlipped(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<TrolleySlipped>(f, "TrolleySlipped", bt::NodeType::CONDITION,
                          "the target trolley slipped out on its way to the dock (once per slip, up to max_slips)", c);
}

}  // namespace trolleybot::nodes
