// TrolleyGone: the target trolley is not where it was seen — the executive
// had it in clear view for manipulation.gone_after camera frames and did not
// detect it (someone moved it; docs/RELIABILITY.md). SUCCESS then: the cycle
// ends without marking it failed, and if the camera finds it elsewhere it is
// a new trolley, selected again. FAILURE otherwise.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class TrolleyGone : public bt::ConditionNode, WithContext {
 public:
  TrolleyGone(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<skills::Target>("target", "{target}", "the trolley target being collected")};
  }
  NodeStatus tick() override {
    const skills::Target t = targetInput(*this);
    const skills::KnownTrolley* k = t.kind == skills::TargetKind::kTrolley ? ctx(*this).trolleys.find(t.id) : nullptr;
    return k && k->state == skills::KnownTrolley::State::kGone ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

}  // namespace

void registerTrolleyGone(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<TrolleyGone>(f, "TrolleyGone", bt::NodeType::CONDITION,
                       "the target trolley is not where it was seen (in clear view and not detected: moved)", c);
}

}  // namespace trolleybot::nodes
