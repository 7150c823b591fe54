// MarkTrolleyFailed: give up on the trolley (putting it down if held). An
// approach that failed puts it off instead while it has deferrals left:
// exploring on may show a way to its handle. So does a grasp that failed:
// a gripper's failure is often not the trolley's (a handle caught askew).
// So does a return that failed, the trolley put down where the robot
// stands: held, the load hides the floor ahead of it from the LiDAR, and
// what someone who stood there left in the map stays until the robot,
// empty, looks again (office seed 1 with every fault, stop 50: a person
// who waited in front of the load walled the robot in, and the trolley was
// given up in the corridor).

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;
using skills::Target;

/// A held trolley is put down first (the gripper: start, poll, cancel), then
/// the trolley is given up or put off; always SUCCESS once it is no longer
/// held (a release that fails leaves it held: FAILURE release_failed).
class MarkTrolleyFailed : public GripperAction {
 public:
  using GripperAction::GripperAction;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("release_failed");
    p.insert(bt::InputPort<Target>("target", "{target}", "the trolley given up"));
    p.insert(bt::InputPort<bool>("put_off_failed_approach", "true",
                                 "a trolley whose approach failed is put off (selection.max_deferrals) before it is "
                                 "given up"));
    p.insert(bt::InputPort<bool>("put_off_failed_return", "true",
                                 "a held trolley whose return to the dock failed is put down and put off "
                                 "(selection.max_deferrals) before it is given up"));
    p.insert(bt::InputPort<bool>("put_off_failed_grasp", "true",
                                 "a trolley whose grasp failed (its three attempts used) is put off "
                                 "(selection.max_deferrals) before it is given up"));
    return p;
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    clearError(*this);
    id_ = c.holding() ? c.held_trolley : targetInput(*this).id;
    if (!c.holding()) return markFailed();
    return releaseWhenStill();  // put it down where it is, once the robot stands
  }

 private:
  NodeStatus succeeded() override {
    ctx(*this).putDownHeld();
    return markFailed();
  }
  NodeStatus failed(const std::string& why) override {
    NodeServices& c = ctx(*this);
    setError(*this, "release_failed", why);
    c.log("giving up on trolley " + std::to_string(id_) + ": the release failed (" + why + "), still held");
    return NodeStatus::FAILURE;
  }
  NodeStatus markFailed() {
    NodeServices& c = ctx(*this);
    KnownTrolley* k = c.trolleys.find(id_);
    if (!k) return NodeStatus::SUCCESS;
    const bool approach = k->reason.rfind("approach failed", 0) == 0;
    const bool grasp = k->reason.rfind("grasp failed", 0) == 0;
    const bool ret = k->reason.rfind("return failed", 0) == 0;
    if (((approach && requireInput<bool>("put_off_failed_approach")) ||
         (grasp && requireInput<bool>("put_off_failed_grasp")) ||
         (ret && requireInput<bool>("put_off_failed_return"))) &&
        putOffTrolley(c, k, k->reason)) {
      if (k->state == KnownTrolley::State::kHeld) {
        // Put down: a seen trolley where it stands (the next detections say where exactly).
        c.trolleys.setState(id_, KnownTrolley::State::kSeen, c.now);
        k->sightings = 0;
      }
      return NodeStatus::SUCCESS;
    }
    c.trolleys.setState(id_, KnownTrolley::State::kFailed, c.now, k->reason.empty() ? "given up" : k->reason);
    c.log("gave up on trolley " + std::to_string(id_) + ": " + (k->reason.empty() ? "given up" : k->reason));
    return NodeStatus::SUCCESS;
  }
  int id_ = -1;
};

}  // namespace

void registerMarkTrolleyFailed(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<MarkTrolleyFailed>(f, "MarkTrolleyFailed", bt::NodeType::ACTION,
                             "give up on the trolley (dropping it if held), with its reason", c);
}

}  // namespace trolleybot::nodes
