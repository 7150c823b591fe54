// ComputePathToPose: Hybrid A* from where the robot stands to `goal`, the
// path written to `path` for FollowPath (Nav2's split of planning from
// following, so that a tree decides when to re-plan: a RateController
// around this node in a PipelineSequence beside FollowPath re-plans at its
// rate while the robot follows the last path).

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class ComputePathToPose : public bt::StatefulActionNode, WithContext {
 public:
  ComputePathToPose(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : StatefulActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("no_path | goal_blocked | start_blocked");
    p.insert(bt::InputPort<Pose2>("goal", "the pose: \"x;y;yaw\" or a blackboard entry ({goal}, {dock})"));
    p.insert(bt::InputPort<bool>("any_heading", "false", "the path may end with any heading (a place to look from)"));
    p.insert(bt::OutputPort<skills::PlannedPath>("path", "the path, for FollowPath"));
    return p;
  }
  // With workers the search runs on one (RUNNING until it is due; halting
  // cancels it); without, in the tick.
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    goal_ = {};
    goal_.pose = requireInput<Pose2>("goal");
    goal_.any_heading = requireInput<bool>("any_heading");
    goal_.holding = c.holding();
    if (!c.navigator.async()) return finish(c.navigator.computePath(c.mapper.map(), c.state.pose, goal_));
    ticket_ = c.navigator.requestPath(c.mapper.map(), c.state.pose, goal_);
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    if (!ticket_.due()) return NodeStatus::RUNNING;
    return finish(ctx(*this).navigator.takePath(ticket_));
  }
  void onHalted() override { ticket_.cancel(); }

 private:
  NodeStatus finish(const std::optional<skills::PlannedPath>& path) {
    NodeServices& c = ctx(*this);
    if (!path) {
      setError(*this, navigationErrorCode(c.navigator), c.navigator.reason());
      c.log("no path to " + describe(goal_.pose.position()) + ": " + c.navigator.reason());
      return NodeStatus::FAILURE;
    }
    clearError(*this);
    setOutput("path", *path);
    return NodeStatus::SUCCESS;
  }
  skills::NavigationGoal goal_;
  Workers::Ticket<skills::RequestOutcome> ticket_;
};

}  // namespace

void registerComputePathToPose(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ComputePathToPose>(f, "ComputePathToPose", bt::NodeType::ACTION,
                             "plan (Hybrid A*) from the robot to a pose; the path for FollowPath", c);
}

}  // namespace trolleybot::nodes
