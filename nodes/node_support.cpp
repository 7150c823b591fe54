#include "nodes/node_support.h"

#include <cmath>
#include <cstdio>

#include "bt/builtin_nodes.h"

namespace trolleybot::nodes {

std::string describe(const skills::Target& t) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s %d at (%.2f, %.2f)", skills::toString(t.kind), t.id, t.point.x(), t.point.y());
  return buf;
}

std::string describe(const Vec2& p) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f)", p.x(), p.y());
  return buf;
}

bt::PortsList errorPorts(const std::string& codes) {
  return {bt::makePort<std::string>(bt::PortDirection::OUTPUT, "error_code", "{error_code}",
                                    "why it failed: " + codes + " (none on success)"),
          bt::makePort<std::string>(bt::PortDirection::OUTPUT, "error_msg", "{error_msg}", "why it failed, in words")};
}

std::string checkIntAtLeast(const bt::NodeConfig& cfg, const std::string& port, int least) {
  const auto n = bt::builtin::literalPort<int>(cfg, port);
  if (n && *n < least) return port + " must be at least " + std::to_string(least) + ", got " + std::to_string(*n);
  return "";
}

void setError(bt::TreeNode& node, const std::string& code, const std::string& msg) {
  node.setOutput("error_code", bt::Any(code));
  node.setOutput("error_msg", bt::Any(msg));
}

void clearError(bt::TreeNode& node) { setError(node, "none", ""); }

skills::Target targetInput(const bt::TreeNode& node) { return node.requireInput<skills::Target>("target"); }

void Driving::onHalted() {
  if (started_) ctx(*this).navigator.cancel();
  started_ = false;
}

bool Driving::drive(const std::vector<skills::GoalCandidate>& candidates) {
  NodeServices& c = ctx(*this);
  started_ = true;
  c.active_node = fullPath();
  if (!c.navigator.start(c.mapper.map(), c.state.pose, candidates, c.now)) {
    planFailed();
    return false;
  }
  return true;
}

void Driving::planFailed() {
  why_ = ctx(*this).navigator.reason();
  code_ = navigationErrorCode();
}

skills::GoalCandidate poseCandidate(const Pose2& pose, bool holding, bool any_heading, bool tight_goal) {
  skills::GoalCandidate c;
  c.goal.pose = pose;
  c.goal.holding = holding;
  c.goal.any_heading = any_heading;
  c.goal.tight_goal = tight_goal;
  return c;
}

std::string planErrorCode(const skills::PlanAttempt& a) {
  if (a.trapped()) return "start_blocked";
  return a.status == skills::PlanResult::Status::kGoalBlocked ? "goal_blocked" : "no_path";
}

void Driving::straight(double distance, bool holding) {
  NodeServices& c = ctx(*this);
  started_ = true;
  c.active_node = fullPath();
  c.navigator.startStraight(c.state.pose, distance, holding);
}

std::string navigationErrorCode(const skills::Navigator& n) {
  if (n.reason().rfind("stopped by the safety check", 0) == 0) return "safety_stop";
  if (n.lastPlanTrapped()) return "start_blocked";
  if (n.reason().rfind("no path", 0) != 0) return "following_failed";
  return n.lastPlanStatus() == skills::PlanResult::Status::kGoalBlocked ? "goal_blocked" : "no_path";
}

bt::NodeStatus GripperAction::poll() {
  const hw::GripperStatus s = ctx(*this).gripper.poll();
  switch (s.state) {
    case hw::GripperStatus::State::kRunning: return bt::NodeStatus::RUNNING;
    case hw::GripperStatus::State::kSucceeded: return succeeded();
    default: return failed(s.reason.empty() ? "the gripper did not start" : s.reason);
  }
}

bt::NodeStatus GripperAction::releaseWhenStill() {
  NodeServices& c = ctx(*this);
  release_pending_ = std::abs(c.state.speed) > 0.02;
  if (release_pending_) return bt::NodeStatus::RUNNING;
  c.gripper.startRelease();
  return poll();
}

namespace {
void logPutOff(NodeServices& c, const std::string& who, const std::string& why) {
  char buf[64];
  std::snprintf(buf, sizeof buf, " put off for %.0f s: ", c.skills.selection.defer_time);
  c.log(who + buf + why);
}
}  // namespace

bool putOffTrolley(NodeServices& c, skills::KnownTrolley* k, const std::string& why) {
  if (!c.memory.putOffTrolley(k->id, c.now, c.skills.selection.max_deferrals, c.skills.selection.defer_time))
    return false;
  logPutOff(c, "trolley " + std::to_string(k->id), why);
  return true;
}

bool putOffProposal(NodeServices& c, int id, const std::string& who, const std::string& why) {
  if (!c.memory.putOffProposal(id, c.now, c.skills.selection.max_deferrals, c.skills.selection.defer_time))
    return false;
  logPutOff(c, who, why);
  return true;
}

}  // namespace trolleybot::nodes
