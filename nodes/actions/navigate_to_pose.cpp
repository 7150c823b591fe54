// NavigateToPose: plan and follow to a pose given in XML ("x;y;yaw") or on
// the blackboard ({dock}, a mission input): the way to drive somewhere with
// or without a trolley, e.g. back to the dock when the mission's time is up.

#include <vector>
#include "bt/builtin_nodes.h"

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Navigator;

class NavigateToPose : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts(
        "no_free_pose | no_path | goal_blocked | start_blocked | safety_stop | following_failed (docs/trees.md)");
    p.insert(bt::InputPort<Pose2>("goal", "the pose: \"x;y;yaw\" [m, m, rad] or a blackboard entry such as {dock}"));
    p.insert(bt::InputPort<double>("radius", "0.0",
                                   "[m] when the goal itself is blocked, a free pose up to this far from it"));
    p.insert(bt::InputPort<bool>("any_heading", "false", "the drive may end with any heading"));
    return p;
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    const auto r = bt::builtin::literalPort<double>(cfg, "radius");
    if (r && !(*r >= 0.0 && *r <= 20.0)) return "radius must be in [0, 20] m, got " + cfg.ports.at("radius");
    return "";
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    clearError(*this);
    const Pose2 goal = requireInput<Pose2>("goal");
    const double radius = requireInput<double>("radius");
    const bool any_heading = requireInput<bool>("any_heading");
    // The goal, then (when it is blocked) a free pose near it: one request.
    std::vector<skills::GoalCandidate> goals{poseCandidate(goal, c.holding(), any_heading)};
    if (radius > 0.0) {
      skills::GoalCandidate near = goals.front();
      near.kind = skills::GoalCandidate::Kind::kFreePoseNear;
      near.point = goal.position();
      near.r_max = radius;
      near.heading = goal.yaw;
      near.only_if_goal_blocked = true;
      goals.push_back(near);
    }
    if (drive(goals)) return NodeStatus::RUNNING;
    return requestFailed();
  }
  NodeStatus onRunning() override {
    switch (navStatus()) {
      case Navigator::Status::kPlanning:
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default:
        if (ctx(*this).navigator.failedPlanning()) return requestFailed();
        return fail(navigationErrorCode(), ctx(*this).navigator.reason());
    }
  }

 private:
  NodeStatus requestFailed() {
    planFailed();
    const std::vector<skills::PlanAttempt>& tries = ctx(*this).navigator.attempts();
    if (tries.size() == 2 && tries.back().skipped && tries.front().status == skills::PlanResult::Status::kGoalBlocked)
      return fail("no_free_pose", "the goal is blocked and no free pose lies within the radius");
    return fail(code_, why_);
  }
  NodeStatus fail(const std::string& code, const std::string& why) {
    started_ = false;
    setError(*this, code, why);
    ctx(*this).log("navigation to a pose failed (" + code + "): " + why);
    return NodeStatus::FAILURE;
  }
};

}  // namespace

void registerNavigateToPose(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<NavigateToPose>(f, "NavigateToPose", bt::NodeType::ACTION,
                          "plan and follow to a pose (\"x;y;yaw\" or {dock}), with or without a trolley", c);
}

}  // namespace trolleybot::nodes
