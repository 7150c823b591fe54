// NavigateTo: plan (Hybrid A*) and follow (NMPC) to a selected target's
// goal pose. A frontier target is done once no frontier is near it; one that
// cannot be driven to is looked at once from a viewpoint; a target whose
// navigation failed `give_up_after` times at one place is given up
// (TargetMemory), so the next selection skips it.

#include <algorithm>
#include <cstdio>
#include <vector>

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Navigator;
using skills::Target;
using skills::TargetKind;

class NavigateTo : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    bt::PortsList p =
        errorPorts("no_path | goal_blocked | start_blocked | safety_stop | following_failed (docs/trees.md)");
    p.insert(bt::InputPort<Target>("target", "{target}", "where to go (from SelectNextTarget)"));
    p.insert(bt::InputPort<int>("give_up_after", "2",
                                "navigations to one place that fail before its target is not selected again"));
    p.insert(bt::InputPort<bool>("viewpoint", "true",
                                 "a frontier whose goal cannot be driven to is looked at once from a viewpoint"));
    return p;
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) { return checkIntAtLeast(cfg, "give_up_after", 1); }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    target_ = targetInput(*this);
    regoaled_ = false;
    viewpoint_ = false;
    fallback_ = false;
    announced_ = false;
    clearError(*this);
    if (explored()) {
      countVisit();
      return NodeStatus::SUCCESS;
    }
    // A frontier is a place to look from: the 360° LiDAR does not care
    // which way the robot faces there. Then, should its goal have no path,
    // a viewpoint of it (one request, off the control period).
    std::vector<skills::GoalCandidate> goals{
        poseCandidate(target_.goal, c.holding(), target_.kind == TargetKind::kFrontier)};
    viewpoint_index_ = -1;
    if (viewpointAllowed()) {
      viewpoint_index_ = static_cast<int>(goals.size());
      goals.push_back(viewpointCandidate());
    }
    if (drive(goals)) return NodeStatus::RUNNING;
    return requestFailed();
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    if (explored()) {
      c.navigator.cancel();
      started_ = false;
      countVisit();
      return NodeStatus::SUCCESS;
    }
    switch (navStatus()) {
      case Navigator::Status::kPlanning: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: return reached();
      case Navigator::Status::kFollowing: announce(); return NodeStatus::RUNNING;
      default: {
        if (c.navigator.failedPlanning()) return requestFailed();
        // Failed on the way. The goal pose itself became blocked (the map
        // filled in around it): once, a new one near the same target point;
        // then (or else) a viewpoint, once.
        first_code_ = navigationErrorCode();
        first_why_ = c.navigator.reason();
        std::vector<skills::GoalCandidate> goals;
        if (c.navigator.lastPlanStatus() == skills::PlanResult::Status::kGoalBlocked && !regoaled_ &&
            target_.kind == TargetKind::kFrontier) {
          regoaled_ = true;
          skills::GoalCandidate near;
          near.kind = skills::GoalCandidate::Kind::kFreePoseNear;
          near.goal = poseCandidate({}, c.holding(), true).goal;
          near.point = target_.point;
          near.r_min = 0.6;
          near.r_max = c.skills.selection.goal_search_radius;
          goals.push_back(near);
        }
        viewpoint_index_ = -1;
        if (viewpointAllowed() && (!goals.empty() || !c.navigator.lastPlanTrapped())) {
          viewpoint_index_ = static_cast<int>(goals.size());
          goals.push_back(viewpointCandidate());
        }
        if (goals.empty()) return fail(first_code_, first_why_);
        fallback_ = true;
        announced_ = false;
        if (drive(goals)) return NodeStatus::RUNNING;
        return requestFailed();
      }
    }
  }

 private:
  NodeStatus reached() {
    announce();
    NodeServices& c = ctx(*this);
    started_ = false;
    if (target_.kind != TargetKind::kFrontier ||
        !c.frontierNear(target_.point, c.skills.selection.frontier_done_radius)) {
      countVisit();
      return NodeStatus::SUCCESS;
    }
    // Reached but still a frontier: nothing more to see from here. Looked
    // at from a viewpoint, not reached: it may still be driven to once the
    // rest is explored.
    c.memory.giveUpFrontier(target_.point, viewpoint_);
    c.log(describe(target_) + (viewpoint_ ? " looked at from a viewpoint and still open: put off until nothing "
                                            "else is left"
                                          : " reached and still open: not selected again"));
    return NodeStatus::SUCCESS;
  }
  /// A frontier target done (reached, or no longer a frontier): the
  /// selection.max_frontier_visits-th time at one place, that place is not
  /// selected again — a frontier that comes back there each time (the face
  /// of a counter seen, then lost) would otherwise hold the robot for good.
  void countVisit() {
    NodeServices& c = ctx(*this);
    const int most = c.skills.selection.max_frontier_visits;
    if (target_.kind != TargetKind::kFrontier || most <= 0 || c.memory.recordFrontierVisit(target_.point) < most)
      return;
    c.memory.giveUpFrontier(target_.point, false);
    c.log(describe(target_) + " done " + std::to_string(most) + " times and back again: not selected again");
  }
  /// Once per frontier target, after its goal pose failed: a drive to a
  /// pose in open space that sees it (FreeSpace::viewpointNear). A room seen
  /// only through its door has its goal poses in the little of it that is
  /// known, which the car-like base may not turn into; from the door the
  /// LiDAR maps the room and the next goals lie in open space.
  bool viewpointAllowed() {
    const double range = ctx(*this).skills.navigation.viewpoint_range;
    return target_.kind == TargetKind::kFrontier && !viewpoint_ && range > 0.0 && requireInput<bool>("viewpoint");
  }
  skills::GoalCandidate viewpointCandidate() {
    const NodeServices& c = ctx(*this);
    const double range = c.skills.navigation.viewpoint_range;
    skills::GoalCandidate v;
    v.kind = skills::GoalCandidate::Kind::kViewpoint;
    v.goal = poseCandidate({}, c.holding(), true).goal;
    v.point = target_.point;
    v.from = c.state.pose.position();
    v.r_min = std::min(1.0, range);
    v.r_max = range;
    v.avoid = target_.goal.position();  // not where the goal that failed was
    v.avoid_radius = 0.3;
    v.unless_trapped = true;
    return v;
  }
  /// The request's result is followed: say so when it is the viewpoint.
  void announce() {
    if (announced_) return;
    announced_ = true;
    NodeServices& c = ctx(*this);
    if (viewpoint_index_ < 0 || c.navigator.chosenCandidate() != viewpoint_index_) return;
    viewpoint_ = true;
    const std::vector<skills::PlanAttempt>& tries = c.navigator.attempts();
    const std::string why = fallback_ ? first_why_ : tries.front().reason;
    c.log("navigation to " + describe(target_) + " failed: " + why + "; looking at it from " +
          describe(c.navigator.goal().pose.position()));
  }
  /// The request found no path for any of its candidates.
  NodeStatus requestFailed() {
    NodeServices& c = ctx(*this);
    planFailed();
    const std::vector<skills::PlanAttempt>& tries = c.navigator.attempts();
    if (fallback_) {
      // The failure on the way is the one to report; what the fallback found, after it.
      return fail(first_code_, first_why_ + "; then: " + why_);
    }
    // The goal's own search, not its viewpoint's.
    if (tries.empty()) return fail(code_, why_);
    std::string why = tries.front().reason.empty() ? why_
                                                   : "no path (" + std::string(skills::toString(tries.front().status)) +
                                                         "): " + tries.front().reason;
    if (tries.size() > 1 && !tries.back().skipped) why += "; its viewpoint: " + tries.back().reason;
    return fail(planErrorCode(tries.front()), why);
  }
  bool explored() const {
    const NodeServices& c = ctx(*this);
    return target_.kind == TargetKind::kFrontier &&
           !c.frontierNear(target_.point, c.skills.selection.frontier_done_radius);
  }
  NodeStatus fail(const std::string& code, const std::string& why) {
    NodeServices& c = ctx(*this);
    started_ = false;
    setError(*this, code, why);
    // A robot that cannot leave where it stands is no fault of the target.
    if (!c.navigator.lastPlanTrapped() && c.memory.recordFailure(target_.point) >= requireInput<int>("give_up_after")) {
      if (target_.kind == TargetKind::kProposal)
        c.memory.giveUpProposal(target_.point);
      else
        c.memory.giveUpFrontier(target_.point, target_.kind == TargetKind::kFrontier);
      c.log("navigation to " + describe(target_) + " failed again, not selected again: " + why);
    } else {
      c.log("navigation to " + describe(target_) + " failed: " + why);
    }
    return NodeStatus::FAILURE;
  }
  Target target_;
  bool regoaled_ = false;
  bool viewpoint_ = false;              ///< driving to a viewpoint of the frontier, not to its goal pose
  bool fallback_ = false;               ///< the request after a failure on the way (a new goal near it, a viewpoint)
  bool announced_ = false;              ///< the request's result has been looked at
  int viewpoint_index_ = -1;            ///< the viewpoint's place among the request's candidates (-1: none)
  std::string first_code_, first_why_;  ///< the failure on the way
};

}  // namespace

void registerNavigateTo(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<NavigateTo>(f, "NavigateTo", bt::NodeType::ACTION,
                      "plan (Hybrid A*) and follow (NMPC) to the target's goal; a frontier is done when explored", c);
}

}  // namespace trolleybot::nodes
