// Release: let go of the held trolley (the gripper: start, poll, cancel);
// SUCCESS, and the trolley collected, only at the dock.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;

class Release : public GripperAction {
 public:
  using GripperAction::GripperAction;
  static bt::PortsList providedPorts() { return errorPorts("not_holding | release_failed | away_from_dock"); }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    clearError(*this);
    if (!c.holding()) {
      setError(*this, "not_holding", "no trolley is held");
      return NodeStatus::FAILURE;
    }
    return releaseWhenStill();
  }

 private:
  NodeStatus succeeded() override {
    NodeServices& c = ctx(*this);
    const bool at_dock = (c.heldLoadPose().position() - c.inputs.dock.position()).norm() <= c.inputs.dock_radius;
    c.trolleys.setState(c.held_trolley, at_dock ? KnownTrolley::State::kCollected : KnownTrolley::State::kFailed, c.now,
                        at_dock ? "" : "released away from the dock");
    c.log(std::string("released trolley ") + std::to_string(c.held_trolley) +
          (at_dock ? " at the dock" : " away from the dock"));
    c.putDownHeld();
    if (at_dock) return NodeStatus::SUCCESS;
    setError(*this, "away_from_dock", "released away from the dock");
    return NodeStatus::FAILURE;
  }
  NodeStatus failed(const std::string& why) override {
    NodeServices& c = ctx(*this);
    if (KnownTrolley* k = c.trolleys.find(c.held_trolley)) k->reason = "release failed: " + why;
    setError(*this, "release_failed", why);
    ctx(*this).log("release failed: " + why);
    return NodeStatus::FAILURE;
  }
};

}  // namespace

void registerRelease(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<Release>(f, "Release", bt::NodeType::ACTION, "let go of the trolley (SUCCESS when at the dock)", c);
}

}  // namespace trolleybot::nodes
