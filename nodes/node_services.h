#pragma once
/// What a mission node may use (issue #30's narrow services): handed to each
/// node instead of the whole MissionContext — a read-only view of the robot
/// and the period, the map to read with the four edits a node makes, the
/// mission's bookkeeping (trolleys, target memory), the target selector,
/// the navigation client and the gripper client. No node senses, maps a scan
/// or commands the base: only the executive does (it holds the robot and the
/// mapper's update).
///
/// The map's edits (judge a proposal, remove one, clear an area, clear what
/// the newest scan sees through) take effect
/// at once rather than as requests applied after the tick: a grasp clears
/// the trolley's cells, and ReturnToDock plans from there in the same tick.

#include <string>
#include <vector>

#include "nodes/mission_context.h"

namespace trolleybot::nodes {

/// The hybrid map, to read, and the edits a node may make to it.
class MapAccess {
 public:
  explicit MapAccess(world_model::HybridMapper& mapper) : mapper_(mapper) {}
  const world_model::HybridMap& map() const { return mapper_.map(); }
  void judgeProposal(int id, world_model::ProposalState state) { mapper_.judgeProposal(id, state); }
  void removeProposal(int id) { mapper_.removeProposal(id); }
  void clearArea(const Polygon2& area) { mapper_.clearArea(area); }
  int clearSeenFree(const Vec2& centre, double radius) { return mapper_.clearSeenFree(centre, radius); }
  std::vector<uint8_t> notSeenNearSince(double since, const OccupancyGrid2D& like) const {
    return mapper_.notSeenNearSince(since, like);
  }

 private:
  world_model::HybridMapper& mapper_;
};

/// The gripper's calls of hw::Robot, and nothing else of it.
class GripperClient {
 public:
  explicit GripperClient(hw::Robot& robot) : robot_(robot) {}
  void startGrasp() { robot_.startGrasp(); }
  void startRelease() { robot_.startRelease(); }
  hw::GripperStatus poll() { return robot_.pollGripper(); }
  void cancel() { robot_.cancelGripper(); }

 private:
  hw::Robot& robot_;
};

class NodeServices {
 public:
  explicit NodeServices(MissionContext& c);

  // The period, as the executive measured it (read-only).
  const double& now;
  const double& start_time;
  const skills::VehicleState& state;
  const std::vector<int>& trolleys_in_view;
  const MotionHistory& motion;
  // The mission's facts and options.
  const RobotModel& model;
  const skills::SkillsOptions& skills;
  const MissionInputs& inputs;
  // The map, the mission's bookkeeping, the skills.
  MapAccess mapper;
  skills::TrolleyRegistry& trolleys;
  skills::TargetSelector& selector;
  skills::TargetMemory& memory;
  skills::Navigator& navigator;
  GripperClient gripper;
  // What the nodes keep between them.
  int& held_trolley;
  std::vector<Polygon2>& safety_ignore;
  bool& approach_touch;  ///< MissionContext::approach_touch
  std::string& active_node;
  std::vector<double>& selection_ms;
  std::vector<int64_t>& selection_work;
  std::vector<skills::Target>& last_tour;  ///< the newest selection's TSP-PC tour (for the operator's views)
  TrolleySearch& search;                   ///< the search for moved trolleys (SelectSearchViewpoint's, journaled)
  /// The mission loop's workers (null without an executive: the nodes
  /// select and plan within their tick).
  Workers* const& workers;

  bool holding() const { return context_.holding(); }
  skills::KnownTrolley* putDownHeld() { return context_.putDownHeld(); }
  void takeHeld(int id, const Pose2& pose) { context_.takeHeld(id, pose); }
  Pose2 heldLoadPose() const { return context_.heldLoadPose(); }
  bool frontierNear(const Vec2& p, double r) const { return context_.frontierNear(p, r); }
  int openFrontiers() const { return context_.openFrontiers(); }
  int pendingProposals() const { return context_.pendingProposals(); }
  int trolleysLeft() const { return context_.trolleysLeft(); }
  bool explorationFinished() const { return context_.explorationFinished(); }
  void log(const std::string& what) { context_.log(what); }
  bool tracing() const { return context_.tracing(); }
  void trace(const std::string& line) { context_.trace(line); }
  Polygon2 trolleyFootprint(const Pose2& pose, double margin) const { return context_.trolleyFootprint(pose, margin); }

 private:
  MissionContext& context_;
};

}  // namespace trolleybot::nodes
