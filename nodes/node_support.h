#pragma once
/// What the mission's BT nodes share (nodes/actions/, nodes/conditions/):
/// access to the mission context, the base of the nodes that drive, the
/// error_code / error_msg ports every failing node writes (their codes are
/// listed in docs/trees.md, so that a tree can branch on the reason), and
/// the registration helper. Not for use outside nodes/.

#include <memory>
#include <string>

#include "bt/factory.h"
#include "nodes/mission_context.h"

namespace trolleybot::nodes {

/// "frontier 3 at (1.00, 2.00)".
std::string describe(const skills::Target& t);
/// "(1.00, 2.00)".
std::string describe(const Vec2& p);

/// The shared context of a mission node; throws when there is none (a tree
/// loaded only to be checked).
class WithContext {
 public:
  explicit WithContext(MissionContext* c) : context_(c) {}
  MissionContext& ctx(const bt::TreeNode& self) const {
    if (!context_)
      throw bt::NodeExecutionError(self.fullPath(), "no mission context (the tree was loaded for checking)");
    return *context_;
  }

 private:
  MissionContext* context_;
};

/// The `error_code` and `error_msg` output ports (defaults {error_code},
/// {error_msg}); `codes` lists the node's codes for the palette.
bt::PortsList errorPorts(const std::string& codes);
/// Writes error_code / error_msg ("none" / "" on success).
void setError(bt::TreeNode& node, const std::string& code, const std::string& msg);
void clearError(bt::TreeNode& node);

/// The target a node reads from its `target` port.
skills::Target targetInput(const bt::TreeNode& node);

/// Base of the nodes that drive: halting stops the navigator (and so the
/// robot); a failed navigation gives its error code (navigationErrorCode).
class Driving : public bt::StatefulActionNode, protected WithContext {
 public:
  Driving(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : StatefulActionNode(name, config), WithContext(c) {}
  void onHalted() override;

 protected:
  /// Starts a planned drive; false (reason in `why_`, code in `code_`) when no path.
  bool drive(const Pose2& goal, bool holding, std::vector<Polygon2> passable = {}, bool any_heading = false,
             bool tight_goal = false);
  void straight(double distance, bool holding);
  skills::Navigator::Status navStatus() { return ctx(*this).navigator.status(); }
  /// The navigator's failure as an error code: start_blocked, goal_blocked,
  /// no_path, safety_stop or following_failed.
  std::string navigationErrorCode() const;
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
  GripperAction(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : StatefulActionNode(name, config), WithContext(c) {}
  bt::NodeStatus onRunning() override { return poll(); }
  void onHalted() override { ctx(*this).robot.cancelGripper(); }

 protected:
  /// The gripper's state as the node's: RUNNING, or succeeded() / failed().
  bt::NodeStatus poll();
  virtual bt::NodeStatus succeeded() = 0;
  virtual bt::NodeStatus failed(const std::string& why) = 0;
};

/// Registers T (constructor (name, config, MissionContext*)) under `id`.
template <typename T>
void addNode(bt::BehaviorTreeFactory& f, const std::string& id, bt::NodeType type, const std::string& doc,
             MissionContext* c) {
  bt::NodeManifest m;
  m.id = id;
  m.type = type;
  m.ports = T::providedPorts();
  m.description = doc;
  if constexpr (bt::kHasLoadCheck<T>) m.load_check = &T::loadCheck;
  f.registerBuilder(
      m, [c](const std::string& name, const bt::NodeConfig& config) { return std::make_unique<T>(name, config, c); });
}

/// A trolley put down away from where it was grasped is known there from
/// then on: the camera's next look at it is the same trolley (given up or
/// released), not a new one to approach.
void putDownHeld(MissionContext& c);

/// Puts trolley `k` off for mission.defer_time while it has deferrals left
/// (mission.max_deferrals); false when none is left (the caller gives it up).
bool putOffTrolley(MissionContext& c, skills::KnownTrolley* k, const std::string& why);

// One registration function per node file.
void registerSelectNextTarget(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerNavigateTo(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerNavigateToPose(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerInspectProposal(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerApproachTrolley(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerGrasp(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerRelease(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerReturnToDock(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerBackUp(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerMarkTrolleyFailed(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerLogEvent(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerIsTargetKind(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerTrolleyInView(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerTrolleyConfirmed(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerIsHolding(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerExplorationComplete(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerIsStuck(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerMissionTimeElapsed(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerComputePathToPose(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerFollowPath(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerTargetExplored(bt::BehaviorTreeFactory& f, MissionContext* c);
void registerGiveUpTarget(bt::BehaviorTreeFactory& f, MissionContext* c);

}  // namespace trolleybot::nodes
