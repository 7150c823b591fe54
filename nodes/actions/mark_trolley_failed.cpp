// MarkTrolleyFailed: give up on the trolley (putting it down if held). An
// approach that failed puts it off instead while it has deferrals left:
// exploring on may show a way to its handle.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;
using skills::Target;

class MarkTrolleyFailed : public bt::SyncActionNode, WithContext {
 public:
  MarkTrolleyFailed(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : SyncActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<Target>("target", "{target}", "the trolley given up"),
            bt::InputPort<bool>("put_off_failed_approach", "true",
                                "a trolley whose approach failed is put off (mission.max_deferrals) before it is "
                                "given up")};
  }
  NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    const Target t = targetInput(*this);
    const int id = c.holding() ? c.held_trolley : t.id;
    if (c.holding()) {
      c.gripper.startRelease();  // put down where it is (a failed release leaves it held: the gripper says so)
      putDownHeld(c);
    }
    KnownTrolley* k = c.trolleys.find(id);
    if (!k) return NodeStatus::SUCCESS;
    if (requireInput<bool>("put_off_failed_approach") && k->reason.rfind("approach failed", 0) == 0 &&
        putOffTrolley(c, k, k->reason))
      return NodeStatus::SUCCESS;
    c.trolleys.setState(id, KnownTrolley::State::kFailed, c.now, k->reason.empty() ? "given up" : k->reason);
    c.log("gave up on trolley " + std::to_string(id) + ": " + (k->reason.empty() ? "given up" : k->reason));
    return NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerMarkTrolleyFailed(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<MarkTrolleyFailed>(f, "MarkTrolleyFailed", bt::NodeType::ACTION,
                             "give up on the trolley (dropping it if held), with its reason", c);
}

}  // namespace trolleybot::nodes
