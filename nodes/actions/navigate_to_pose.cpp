// NavigateToPose: plan and follow to a pose given in XML ("x;y;yaw") or on
// the blackboard ({dock}, a mission input): the way to drive somewhere with
// or without a trolley, e.g. back to the dock when the mission's time is up.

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
    if (drive(goal, c.holding(), {}, any_heading)) return NodeStatus::RUNNING;
    if (code_ != "goal_blocked" || radius <= 0.0) return fail(code_, why_);
    const std::optional<Pose2> near =
        c.navigator.freePoseNear(c.mapper.map(), goal.position(), 0.0, radius, c.holding(), goal.yaw);
    if (!near) return fail("no_free_pose", "the goal is blocked and no free pose lies within the radius");
    if (drive(*near, c.holding(), {}, any_heading)) return NodeStatus::RUNNING;
    return fail(code_, why_);
  }
  NodeStatus onRunning() override {
    switch (navStatus()) {
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default: return fail(navigationErrorCode(), ctx(*this).navigator.reason());
    }
  }

 private:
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
