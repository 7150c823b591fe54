// InspectProposal: drive to a proposal's viewpoint (Eq. 6) and look for
// inspect_dwell; the camera confirms a trolley on the way or there. A first
// look without a trolley leaves the proposal inspected, a second (from
// another viewpoint) rejects it. `give_up_after` failed drives put it off
// for selection.defer_time (someone standing in the way has gone by then),
// and when its selection.max_deferrals are used up, reject it. A drive that
// failed because the robot could not leave where it stands does not count.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Navigator;
using skills::Target;
using skills::TargetKind;

class InspectProposal : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("no_path | goal_blocked | start_blocked | safety_stop | following_failed");
    p.insert(bt::InputPort<Target>("target", "{target}", "a proposal target"));
    p.insert(bt::InputPort<int>("give_up_after", "2",
                                "failed drives to its viewpoint before the proposal is put off (selection.defer_time), "
                                "or rejected when its selection.max_deferrals are used up"));
    return p;
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) { return checkIntAtLeast(cfg, "give_up_after", 1); }
  NodeStatus onStart() override {
    target_ = targetInput(*this);
    if (target_.kind != TargetKind::kProposal)
      throw bt::NodeExecutionError(fullPath(),
                                   "target is a " + std::string(skills::toString(target_.kind)) + ", not a proposal");
    looking_ = false;
    clearError(*this);
    if (confirmed()) return NodeStatus::SUCCESS;
    if (!drive(target_.goal, false)) return failed(code_, why_);
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    if (confirmed()) {
      c.navigator.cancel();
      started_ = false;
      return NodeStatus::SUCCESS;
    }
    if (!looking_) {
      switch (navStatus()) {
        case Navigator::Status::kPlanning:
        case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
        case Navigator::Status::kReached:
          looking_ = true;
          look_until_ = c.now + c.skills.manipulation.inspect_dwell;
          return NodeStatus::RUNNING;
        default: return failed(navigationErrorCode(), c.navigator.reason());
      }
    }
    if (c.now < look_until_) return NodeStatus::RUNNING;
    started_ = false;
    const world_model::ProposalState now_state = state() == world_model::ProposalState::kNew
                                                     ? world_model::ProposalState::kInspected
                                                     : world_model::ProposalState::kRejected;
    c.mapper.judgeProposal(target_.id, now_state);
    c.log(describe(target_) + ": no trolley seen, " + world_model::toString(now_state));
    return NodeStatus::SUCCESS;
  }

 private:
  world_model::ProposalState state() const {
    for (const auto& p : ctx(*this).mapper.map().proposals)
      if (p.id == target_.id) return p.state;
    return world_model::ProposalState::kRejected;
  }
  bool confirmed() const { return state() == world_model::ProposalState::kTrolley; }
  NodeStatus failed(const std::string& code, const std::string& why) {
    NodeServices& c = ctx(*this);
    started_ = false;
    setError(*this, code, why);
    // A robot that cannot leave where it stands is no fault of the
    // proposal (office seed 5, stop 55: boxed in, five proposals took two
    // failures each in 2 s, one of them a trolley); the tree's recovery
    // backs up or waits.
    if (c.navigator.lastPlanTrapped()) {
      c.log(describe(target_) + ": viewpoint not reached: " + why + " (the robot's start: not counted against it)");
      return NodeStatus::FAILURE;
    }
    const int failures = c.memory.recordProposalFailure(target_.id);
    if (failures >= requireInput<int>("give_up_after")) {
      // A drive that failed may have met someone standing in the way, or a
      // trolley being pushed past (office seed 6: a person at the viewpoint
      // rejected a trolley for good): put off first, as a trolley is.
      c.memory.clearProposalFailures(target_.id);
      const std::string who = describe(target_) + ": " + std::to_string(failures) + " failed drive" +
                              (failures == 1 ? "" : "s") + " to its viewpoint,";
      if (putOffProposal(c, target_.id, who, why)) return NodeStatus::FAILURE;
      c.mapper.judgeProposal(target_.id, world_model::ProposalState::kRejected);
      c.log(describe(target_) + " unreachable, rejected: " + why);
    } else {
      c.log(describe(target_) + ": viewpoint not reached: " + why);
    }
    return NodeStatus::FAILURE;
  }
  Target target_;
  bool looking_ = false;
  double look_until_ = 0.0;
};

}  // namespace

void registerInspectProposal(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<InspectProposal>(f, "InspectProposal", bt::NodeType::ACTION,
                           "drive to the proposal's viewpoint and look; two looks without a trolley reject it", c);
}

}  // namespace trolleybot::nodes
