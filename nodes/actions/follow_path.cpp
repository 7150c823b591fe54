// FollowPath: the NMPC along the path ComputePathToPose gave. A new path on
// the port while it runs (a re-plan) replaces the old one in the same
// navigation; the navigator's own checks (a blocked path, a stall) stay on.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Navigator;

class FollowPath : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("path_blocked | safety_stop | following_failed");
    p.insert(bt::InputPort<skills::PlannedPath>("path", "{path}", "from ComputePathToPose"));
    return p;
  }
  NodeStatus onStart() override {
    clearError(*this);
    NodeServices& c = ctx(*this);
    const skills::PlannedPath path = requireInput<skills::PlannedPath>("path");
    started_ = true;
    c.active_node = fullPath();
    if (!c.navigator.follow(c.mapper.map(), path, c.state.pose, c.now)) return stale();
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    const skills::PlannedPath path = requireInput<skills::PlannedPath>("path");
    if (path.id != c.navigator.followingId() && navStatus() == Navigator::Status::kFollowing) {
      // A re-plan (Navigator::totalReplans counts it).
      if (!c.navigator.follow(c.mapper.map(), path, c.state.pose, c.now)) return stale();
    }
    switch (navStatus()) {
      case Navigator::Status::kPlanning:
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default:
        started_ = false;
        setError(*this, navigationErrorCode() == "safety_stop" ? "safety_stop" : "following_failed",
                 c.navigator.reason());
        c.log("following the path failed: " + c.navigator.reason());
        return NodeStatus::FAILURE;
    }
  }

 private:
  /// A path planned on an older map, blocked on the current one.
  NodeStatus stale() {
    NodeServices& c = ctx(*this);
    c.navigator.cancel();
    started_ = false;
    setError(*this, "path_blocked", c.navigator.reason());
    c.log("the path to follow is blocked on the current map: " + c.navigator.reason());
    return NodeStatus::FAILURE;
  }
};

}  // namespace

void registerFollowPath(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<FollowPath>(f, "FollowPath", bt::NodeType::ACTION,
                      "follow (NMPC) the path from ComputePathToPose; a new path while following replaces it", c);
}

}  // namespace trolleybot::nodes
