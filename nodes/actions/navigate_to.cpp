// NavigateTo: plan (Hybrid A*) and follow (NMPC) to a selected target's
// goal pose. A frontier target is done once no frontier is near it; one that
// cannot be driven to is looked at once from a viewpoint; a target whose
// navigation failed `give_up_after` times at one place is given up
// (TargetMemory), so the next selection skips it.

#include <algorithm>
#include <cstdio>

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
    target_ = targetInput(*this);
    regoaled_ = false;
    viewpoint_ = false;
    clearError(*this);
    if (explored()) {
      countVisit();
      return NodeStatus::SUCCESS;
    }
    // A frontier is a place to look from: the 360° LiDAR does not care
    // which way the robot faces there.
    if (!drive(target_.goal, ctx(*this).holding(), {}, target_.kind == TargetKind::kFrontier)) {
      const std::string code = code_;  // the goal's, not its viewpoint's
      if (lookFromViewpoint(why_)) return NodeStatus::RUNNING;
      return fail(code, why_);
    }
    return NodeStatus::RUNNING;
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
      case Navigator::Status::kReached: return reached();
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      default: {
        // The goal pose itself became blocked (the map filled in around
        // it): once, a new one near the same target point.
        if (c.navigator.lastPlanStatus() == skills::PlanResult::Status::kGoalBlocked && !regoaled_ &&
            target_.kind == TargetKind::kFrontier) {
          regoaled_ = true;
          if (const auto g = c.navigator.freePoseNear(c.mapper.map(), target_.point, 0.6,
                                                      c.skills.mission.goal_search_radius, c.holding()))
            if (drive(*g, c.holding(), {}, true)) return NodeStatus::RUNNING;
        }
        const std::string code = navigationErrorCode();
        if (lookFromViewpoint(c.navigator.reason())) return NodeStatus::RUNNING;
        return fail(code, why_);
      }
    }
  }

 private:
  NodeStatus reached() {
    NodeServices& c = ctx(*this);
    started_ = false;
    if (target_.kind != TargetKind::kFrontier ||
        !c.frontierNear(target_.point, c.skills.mission.frontier_done_radius)) {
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
  /// mission.max_frontier_visits-th time at one place, that place is not
  /// selected again — a frontier that comes back there each time (the face
  /// of a counter seen, then lost) would otherwise hold the robot for good.
  void countVisit() {
    NodeServices& c = ctx(*this);
    const int most = c.skills.mission.max_frontier_visits;
    if (target_.kind != TargetKind::kFrontier || most <= 0 || c.memory.recordFrontierVisit(target_.point) < most)
      return;
    c.memory.giveUpFrontier(target_.point, false);
    c.log(describe(target_) + " done " + std::to_string(most) + " times and back again: not selected again");
  }
  /// Once per frontier target, after its goal pose failed: a drive to a
  /// pose in open space that sees it (Navigator::viewpointNear). A room seen
  /// only through its door has its goal poses in the little of it that is
  /// known, which the car-like base may not turn into; from the door the
  /// LiDAR maps the room and the next goals lie in open space.
  bool lookFromViewpoint(const std::string& why) {
    NodeServices& c = ctx(*this);
    const double range = c.skills.mission.viewpoint_range;
    const std::string first = why;
    why_ = why;  // the reason when there is no viewpoint
    if (target_.kind != TargetKind::kFrontier || viewpoint_ || range <= 0.0 || c.navigator.lastPlanTrapped() ||
        !requireInput<bool>("viewpoint"))
      return false;
    viewpoint_ = true;
    const std::optional<Pose2> v = c.navigator.viewpointNear(c.mapper.map(), target_.point, c.state.pose.position(),
                                                             std::min(1.0, range), range, c.holding());
    if (!v || (v->position() - target_.goal.position()).norm() < 0.3) return false;
    if (!drive(*v, c.holding(), {}, true)) {
      why_ = first + "; its viewpoint: " + why_;
      return false;
    }
    c.log("navigation to " + describe(target_) + " failed: " + first + "; looking at it from " +
          describe(v->position()));
    return true;
  }
  bool explored() const {
    const NodeServices& c = ctx(*this);
    return target_.kind == TargetKind::kFrontier &&
           !c.frontierNear(target_.point, c.skills.mission.frontier_done_radius);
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
  bool viewpoint_ = false;  ///< driving to a viewpoint of the frontier, not to its goal pose
};

}  // namespace

void registerNavigateTo(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<NavigateTo>(f, "NavigateTo", bt::NodeType::ACTION,
                      "plan (Hybrid A*) and follow (NMPC) to the target's goal; a frontier is done when explored", c);
}

}  // namespace trolleybot::nodes
