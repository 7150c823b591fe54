// Grasp and Release: the gripper as an action (hw::Robot::startGrasp /
// startRelease, polled every tick until done, cancelled when halted). The
// simulator's gripper is done at once, so both finish in the tick that
// starts them there; a real gripper keeps them RUNNING for its seconds.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using hw::GripperStatus;
using skills::KnownTrolley;
using skills::Target;

/// Start, poll, cancel: the shape both gripper nodes share.
class GripperAction : public bt::StatefulActionNode, protected WithContext {
 public:
  GripperAction(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : StatefulActionNode(name, config), WithContext(c) {}
  NodeStatus onRunning() override { return poll(); }
  void onHalted() override { ctx(*this).robot.cancelGripper(); }

 protected:
  NodeStatus poll() {
    const GripperStatus s = ctx(*this).robot.pollGripper();
    switch (s.state) {
      case GripperStatus::State::kRunning: return NodeStatus::RUNNING;
      case GripperStatus::State::kSucceeded: return succeeded();
      default: return failed(s.reason.empty() ? "the gripper did not start" : s.reason);
    }
  }
  virtual NodeStatus succeeded() = 0;
  virtual NodeStatus failed(const std::string& why) = 0;
};

class Grasp : public GripperAction {
 public:
  using GripperAction::GripperAction;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("unknown_trolley | grasp_failed");
    p.insert(bt::InputPort<Target>("target", "{target}", "the trolley to take"));
    return p;
  }
  NodeStatus onStart() override {
    MissionContext& c = ctx(*this);
    target_ = targetInput(*this);
    clearError(*this);
    KnownTrolley* k = c.trolleys.find(target_.id);
    if (!k) {
      setError(*this, "unknown_trolley", "the target is no known trolley");
      return NodeStatus::FAILURE;
    }
    ++k->grasp_attempts;
    c.robot.startGrasp();
    return poll();
  }

 private:
  NodeStatus succeeded() override {
    MissionContext& c = ctx(*this);
    KnownTrolley* k = c.trolleys.find(target_.id);
    if (!k) return failed("the trolley is no longer known");
    c.held_trolley = k->id;
    c.trolleys.setState(k->id, KnownTrolley::State::kHeld);
    // Where it stood is free now: it moves with the robot.
    c.mapper.clearArea(c.trolleyFootprint(k->pose, 0.2));
    if (k->proposal >= 0) c.mapper.removeProposal(k->proposal);
    for (const auto& p : c.mapper.map().proposals)
      if ((p.centroid - k->pose.position()).norm() < c.skills.mission.proposal_match_distance) {
        c.mapper.removeProposal(p.id);
        break;
      }
    c.log("grasped " + describe(target_));
    return NodeStatus::SUCCESS;
  }
  NodeStatus failed(const std::string& why) override {
    MissionContext& c = ctx(*this);
    if (KnownTrolley* k = c.trolleys.find(target_.id)) k->reason = "grasp failed: " + why;
    setError(*this, "grasp_failed", why);
    c.log("grasp of " + describe(target_) + " failed: " + why);
    return NodeStatus::FAILURE;
  }
  Target target_;
};

class Release : public GripperAction {
 public:
  using GripperAction::GripperAction;
  static bt::PortsList providedPorts() { return errorPorts("not_holding | release_failed | away_from_dock"); }
  NodeStatus onStart() override {
    MissionContext& c = ctx(*this);
    clearError(*this);
    if (!c.holding()) {
      setError(*this, "not_holding", "no trolley is held");
      return NodeStatus::FAILURE;
    }
    c.robot.startRelease();
    return poll();
  }

 private:
  NodeStatus succeeded() override {
    MissionContext& c = ctx(*this);
    const bool at_dock = (c.state.pose.transform({c.model.gripper.offset + c.model.gripper.handle_to_centre, 0.0}) -
                          c.inputs.dock.position())
                             .norm() <= c.inputs.dock_radius;
    c.trolleys.setState(c.held_trolley, at_dock ? KnownTrolley::State::kCollected : KnownTrolley::State::kFailed, c.now,
                        at_dock ? "" : "released away from the dock");
    c.log(std::string("released trolley ") + std::to_string(c.held_trolley) +
          (at_dock ? " at the dock" : " away from the dock"));
    putDownHeld(c);
    if (at_dock) return NodeStatus::SUCCESS;
    setError(*this, "away_from_dock", "released away from the dock");
    return NodeStatus::FAILURE;
  }
  NodeStatus failed(const std::string& why) override {
    setError(*this, "release_failed", why);
    ctx(*this).log("release failed: " + why);
    return NodeStatus::FAILURE;
  }
};

}  // namespace

void registerGrasp(bt::BehaviorTreeFactory& f, MissionContext* c) {
  addNode<Grasp>(f, "Grasp", bt::NodeType::ACTION, "take the trolley's handle (the gripper: start, poll, cancel)", c);
}

void registerRelease(bt::BehaviorTreeFactory& f, MissionContext* c) {
  addNode<Release>(f, "Release", bt::NodeType::ACTION, "let go of the trolley (SUCCESS when at the dock)", c);
}

}  // namespace trolleybot::nodes
