// Grasp: take the trolley's handle (the gripper: start, poll, cancel — see
// GripperAction); on success the place where it stood is cleared in the map.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;
using skills::Target;

class Grasp : public GripperAction {
 public:
  using GripperAction::GripperAction;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("unknown_trolley | grasp_failed");
    p.insert(bt::InputPort<Target>("target", "{target}", "the trolley to take"));
    return p;
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    target_ = targetInput(*this);
    clearError(*this);
    KnownTrolley* k = c.trolleys.find(target_.id);
    if (!k) {
      setError(*this, "unknown_trolley", "the target is no known trolley");
      return NodeStatus::FAILURE;
    }
    ++k->grasp_attempts;
    c.gripper.startGrasp();
    return poll();
  }

 private:
  NodeStatus succeeded() override {
    NodeServices& c = ctx(*this);
    KnownTrolley* k = c.trolleys.find(target_.id);
    if (!k) return failed("the trolley is no longer known");
    c.takeHeld(k->id, k->pose);
    c.trolleys.setState(k->id, KnownTrolley::State::kHeld);
    // Where it stood is free now: it moves with the robot.
    c.mapper.clearArea(c.trolleyFootprint(k->pose, c.skills.manipulation.grasp_clear_margin));
    if (k->proposal >= 0) c.mapper.removeProposal(k->proposal);
    for (const auto& p : c.mapper.map().proposals)
      if ((p.centroid - k->pose.position()).norm() < c.skills.manipulation.proposal_match_distance) {
        c.mapper.removeProposal(p.id);
        break;
      }
    c.log("grasped " + describe(target_));
    return NodeStatus::SUCCESS;
  }
  NodeStatus failed(const std::string& why) override {
    NodeServices& c = ctx(*this);
    if (KnownTrolley* k = c.trolleys.find(target_.id)) k->reason = "grasp failed: " + why;
    setError(*this, "grasp_failed", why);
    c.log("grasp of " + describe(target_) + " failed: " + why);
    return NodeStatus::FAILURE;
  }
  Target target_;
};

}  // namespace

void registerGrasp(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<Grasp>(f, "Grasp", bt::NodeType::ACTION, "take the trolley's handle (the gripper: start, poll, cancel)", c);
}

}  // namespace trolleybot::nodes
