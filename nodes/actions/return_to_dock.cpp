// ReturnToDock: carry the held trolley to the dock — the base pose that puts
// the load's centre on the dock, for headings from the dock's own around the
// circle, the first that has a path (one navigation request: the searches
// run off the control period).

#include <cmath>
#include <vector>

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Navigator;

class ReturnToDock : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    return errorPorts("not_holding | no_path | goal_blocked | start_blocked | safety_stop | following_failed");
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    clearError(*this);
    if (!c.holding()) {
      setError(*this, "not_holding", "no trolley is held (NavigateToPose goal=\"{dock}\" drives there empty)");
      return NodeStatus::FAILURE;
    }
    // Every heading as one request, tried in order off the control period.
    const GripperModel& g = c.model.gripper;
    const double reach = g.offset + g.handle_to_centre;
    std::vector<skills::GoalCandidate> headings;
    for (int k = 0; k < 8; ++k) {
      const int j = (k % 2 == 0) ? k / 2 : -(k + 1) / 2;
      const double yaw = wrapAngle(c.inputs.dock.yaw + j * M_PI / 4);
      headings.push_back(
          poseCandidate({c.inputs.dock.x - reach * std::cos(yaw), c.inputs.dock.y - reach * std::sin(yaw), yaw}, true));
    }
    if (drive(headings)) return NodeStatus::RUNNING;
    return noPath();
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    switch (navStatus()) {
      case Navigator::Status::kPlanning:
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default:
        if (c.navigator.failedPlanning()) {
          planFailed();
          return noPath();
        }
        return fail(navigationErrorCode(), c.navigator.reason());
    }
  }

 private:
  // The navigator reports the first search that failed for want of a path
  // (not a heading whose pose is blocked), when there is one.
  NodeStatus noPath() { return fail(code_, "no path to the dock holding the trolley: " + why_); }
  NodeStatus fail(const std::string& code, const std::string& why) {
    NodeServices& c = ctx(*this);
    started_ = false;
    setError(*this, code, why);
    if (skills::KnownTrolley* k = c.trolleys.find(c.held_trolley)) k->reason = why;
    c.log("return to the dock failed: " + why);
    return NodeStatus::FAILURE;
  }
};

}  // namespace

void registerReturnToDock(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ReturnToDock>(f, "ReturnToDock", bt::NodeType::ACTION,
                        "carry the held trolley to the dock (FAILURE not_holding when nothing is held)", c);
}

}  // namespace trolleybot::nodes
