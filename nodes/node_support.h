#pragma once
/// What the mission's BT nodes share (nodes/actions/, nodes/conditions/):
/// access to the mission context, the base of the nodes that drive, the
/// error_code / error_msg ports every failing node writes (their codes are
/// listed in docs/trees.md, so that a tree can branch on the reason), and
/// the registration helper. Not for use outside nodes/.

#include <memory>
#include <string>

#include "bt/factory.h"
#include "nodes/node_services.h"

namespace trolleybot::nodes {

/// "frontier 3 at (1.00, 2.00)".
std::string describe(const skills::Target& t);
/// "(1.00, 2.00)".
std::string describe(const Vec2& p);

/// The services of a mission node (NodeServices: not the whole mission
/// context); throws when there are none (a tree loaded only to be checked).
using ServicesPtr = std::shared_ptr<NodeServices>;

class WithContext {
 public:
  explicit WithContext(ServicesPtr s) : services_(std::move(s)) {}
  NodeServices& ctx(const bt::TreeNode& self) const {
    if (!services_)
      throw bt::NodeExecutionError(self.fullPath(), "no mission context (the tree was loaded for checking)");
    return *services_;
  }

 private:
  ServicesPtr services_;  ///< shared by the nodes of a mission's trees
};

/// The `error_code` and `error_msg` output ports (defaults {error_code},
/// {error_msg}); `codes` lists the node's codes for the palette.
bt::PortsList errorPorts(const std::string& codes);
/// A load check: the literal integer on `port`, if any, is at least `least`
/// ("" when fine, otherwise what is wrong).
std::string checkIntAtLeast(const bt::NodeConfig& cfg, const std::string& port, int least);
/// Writes error_code / error_msg ("none" / "" on success).
void setError(bt::TreeNode& node, const std::string& code, const std::string& msg);
void clearError(bt::TreeNode& node);

/// The target a node reads from its `target` port.
skills::Target targetInput(const bt::TreeNode& node);

/// The navigator's last failure (a search or a navigation) as an error
/// code: start_blocked, goal_blocked, no_path, safety_stop or following_failed.
std::string navigationErrorCode(const skills::Navigator& navigator);
/// One search's failure as an error code: start_blocked, goal_blocked or no_path.
std::string planErrorCode(const skills::PlanAttempt& attempt);

/// A goal pose as a navigation request's candidate.
skills::GoalCandidate poseCandidate(const Pose2& pose, bool holding, bool any_heading = false, bool tight_goal = false);

/// Base of the nodes that drive: halting stops the navigator (and so the
/// robot); a failed navigation gives its error code (navigationErrorCode).
class Driving : public bt::StatefulActionNode, protected WithContext {
 public:
  Driving(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : StatefulActionNode(name, config), WithContext(c) {}
  void onHalted() override;

 protected:
  /// Starts a planned drive to the first of `candidates` with a path. With
  /// workers the search runs on them (navStatus() kPlanning until it is
  /// due; a failure comes as kFailed with failedPlanning()); without, false
  /// (reason in `why_`, code in `code_`) when no candidate has a path.
  bool drive(const std::vector<skills::GoalCandidate>& candidates);
  bool drive(const Pose2& goal, bool holding, bool any_heading = false, bool tight_goal = false) {
    return drive({poseCandidate(goal, holding, any_heading, tight_goal)});
  }
  /// After a request failed (drive() false, or kFailed with failedPlanning()): `why_`, `code_`.
  void planFailed();
  void straight(double distance, bool holding);
  skills::Navigator::Status navStatus() { return ctx(*this).navigator.status(); }
  std::string navigationErrorCode() const { return nodes::navigationErrorCode(ctx(*this).navigator); }
  bool started_ = false;
  std::string why_, code_;
};

/// Base of the gripper nodes (Grasp, Release): the gripper as an action —
/// hw::Robot::startGrasp / startRelease in onStart, polled every tick until
/// done, cancelled when halted. The simulator's gripper is done at once, so
/// they finish in the tick that starts them there; a real gripper keeps
/// them RUNNING for its seconds.
class GripperAction : public bt::StatefulActionNode, protected WithContext {
 public:
  GripperAction(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : StatefulActionNode(name, config), WithContext(c) {}
  bt::NodeStatus onRunning() override { return release_pending_ ? releaseWhenStill() : poll(); }
  void onHalted() override {
    release_pending_ = false;
    ctx(*this).gripper.cancel();
  }

 protected:
  /// The gripper's state as the node's: RUNNING, or succeeded() / failed().
  bt::NodeStatus poll();
  /// Opens the gripper once the robot stands still, RUNNING until then (the
  /// executive stops a robot no navigation drives). A load let go of while
  /// the robot still rolls is run into: a return given up at 0.71 m/s on
  /// office seed 3 put its trolley down at the bumper, and the bumper hit it.
  bt::NodeStatus releaseWhenStill();

 private:
  bool release_pending_ = false;
  virtual bt::NodeStatus succeeded() = 0;
  virtual bt::NodeStatus failed(const std::string& why) = 0;
};

/// Registers T (constructor (name, config, NodeServices*)) under `id`.
template <typename T>
void addNode(bt::BehaviorTreeFactory& f, const std::string& id, bt::NodeType type, const std::string& doc,
             const ServicesPtr& c) {
  bt::NodeManifest m;
  m.id = id;
  m.type = type;
  m.ports = T::providedPorts();
  m.description = doc;
  if constexpr (bt::kHasLoadCheck<T>) m.load_check = &T::loadCheck;
  f.registerBuilder(
      m, [c](const std::string& name, const bt::NodeConfig& config) { return std::make_unique<T>(name, config, c); });
}

/// Puts trolley `k` off for selection.defer_time while it has deferrals left
/// (selection.max_deferrals); false when none is left (the caller gives it up).
bool putOffTrolley(NodeServices& c, skills::KnownTrolley* k, const std::string& why);
/// The same for proposal `id`; the log says `who` + " put off for T s: " + `why`.
bool putOffProposal(NodeServices& c, int id, const std::string& who, const std::string& why);

// One registration function per node file.
void registerSelectNextTarget(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerNavigateTo(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerNavigateToPose(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerInspectProposal(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerApproachTrolley(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerGrasp(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerRelease(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerReturnToDock(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerBackUp(bt::BehaviorTreeFactory& f, const ServicesPtr& c);  // and DriveOnHeading
void registerMarkTrolleyFailed(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerLogEvent(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerClearMapAround(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerIsTargetKind(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerTrolleyInView(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerTrolleyConfirmed(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerIsHolding(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerTrolleySlipped(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerTrolleyGone(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerExplorationComplete(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerIsStuck(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerMissionTimeElapsed(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerComputePathToPose(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerFollowPath(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerTargetExplored(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerGiveUpTarget(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerComputeViewpoint(bt::BehaviorTreeFactory& f, const ServicesPtr& c);
void registerSelectSearchViewpoint(bt::BehaviorTreeFactory& f, const ServicesPtr& c);

}  // namespace trolleybot::nodes
