// ReturnToDock: carry the held trolley to the dock — the base pose that puts
// the load's centre on the dock, for headings from the dock's own around the
// circle, the first that has a path (one navigation request: the searches
// run off the control period). When every one of them is blocked in the map
// (someone stood on the dock when it was last seen), first to a free pose
// 1.5–4 m from the dock, then to the dock again from there.

#include <cmath>
#include <map>
#include <string>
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
    // The dock's place blocked in the map (someone stood there when it was
    // last seen, and the map has not seen them go): first to a free pose
    // near it, that looks at it; from there, the dock again.
    skills::GoalCandidate near;
    near.kind = skills::GoalCandidate::Kind::kFreePoseNear;
    near.goal.holding = true;
    near.point = c.inputs.dock.position();
    near.r_min = 1.5;
    near.r_max = 4.0;
    near.only_if_goal_blocked = true;
    near_index_ = static_cast<int>(headings.size());
    headings.push_back(near);
    headings_ = headings;
    headings_.pop_back();
    went_near_ = false;
    if (drive(headings)) return NodeStatus::RUNNING;
    return noPath();
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    switch (navStatus()) {
      case Navigator::Status::kPlanning:
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached:
        if (!went_near_ && c.navigator.chosenCandidate() == near_index_) {
          went_near_ = true;  // near the dock, which it sees now: the dock itself
          c.log("near the dock, whose place was blocked in the map: to the dock again");
          if (drive(headings_)) return NodeStatus::RUNNING;
          return noPath();
        }
        started_ = false;
        return NodeStatus::SUCCESS;
      default:
        if (c.navigator.failedPlanning()) {
          planFailed();
          return noPath();
        }
        return fail(navigationErrorCode(), c.navigator.reason());
    }
  }

 private:
  std::vector<skills::GoalCandidate> headings_;  ///< the dock's poses, without the one near it
  int near_index_ = -1;                          ///< the candidate near the dock
  bool went_near_ = false;
  // The navigator reports the first search that failed for want of a path
  // (not a heading whose pose is blocked), when there is one.
  NodeStatus noPath() { return fail(code_, "no path to the dock holding the trolley: " + why_ + attemptsSummary()); }
  /// What each of the request's candidates came to, counted by error code
  /// (the reason above names only the first failure): " (dock poses: 6
  /// goal_blocked, 2 no_path; near the dock: skipped)".
  std::string attemptsSummary() const {
    const std::vector<skills::PlanAttempt>& attempts = ctx(*this).navigator.attempts();
    if (attempts.empty()) return "";
    std::map<std::string, int> dock, near;
    for (size_t i = 0; i < attempts.size(); ++i) {
      const skills::PlanAttempt& a = attempts[i];
      ++(static_cast<int>(i) < near_index_ ? dock : near)[a.skipped ? "skipped" : planErrorCode(a)];
    }
    auto list = [](const std::map<std::string, int>& m) {
      std::string out;
      for (const auto& [code, n] : m) out += (out.empty() ? "" : ", ") + std::to_string(n) + " " + code;
      return out;
    };
    std::string out = " (dock poses: " + list(dock);
    if (!near.empty()) out += "; near the dock: " + list(near);
    return out + ")";
  }
  NodeStatus fail(const std::string& code, const std::string& why) {
    NodeServices& c = ctx(*this);
    started_ = false;
    setError(*this, code, why);
    if (skills::KnownTrolley* k = c.trolleys.find(c.held_trolley)) k->reason = "return failed: " + why;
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
