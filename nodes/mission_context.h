#pragma once
/// The mission's state, owned by the executive (DESIGN.md: the hybrid map is
/// shared world state, not copied through the blackboard): the robot, the
/// mapper, the confirmed trolleys, the target selector and the target
/// memory it reads, the navigator that drives every control period, and
/// what the executive measured this period. Data between nodes travels
/// through ports (docs/trees.md); this holds what outlives a node. The
/// nodes do not see it whole: each gets NodeServices (nodes/node_services.h),
/// a read-only view of the period, the map with its three edits, the
/// bookkeeping, the navigator and the gripper client.

#include <string>
#include <utility>
#include <vector>

#include "common/robot_model.h"
#include "hw/robot.h"
#include "nodes/event_sink.h"
#include "nodes/localizer.h"
#include "skills/mission_types.h"
#include "skills/navigator.h"
#include "skills/target_memory.h"
#include "skills/target_options.h"
#include "skills/target_selector.h"
#include "skills/trolley_registry.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::nodes {

/// The mission's given facts.
struct MissionInputs {
  Pose2 dock;                ///< where trolleys are released (the operator's; the simulator's world dock)
  double dock_radius = 0.8;  ///< [m] a trolley whose centre ends within it counts as delivered
  /// The area to explore (the operator's: the building's outline or the map
  /// bounds; the simulator's world bounds): frontiers outside it are not
  /// targets and do not keep the exploration open, so that a building with
  /// an open outside door is explored, not the street. Empty: unbounded.
  Polygon2 area;
};

/// One thing that happened, for the summary and the terminal.
struct MissionEvent {
  double t = 0.0;
  std::string what;
};

/// The search for trolleys moved after they were seen (SelectSearchViewpoint):
/// the mission's, so that the journal carries it across a restart.
struct TrolleySearch {
  int planned_for = -1;          ///< the number of gone trolleys the viewpoints were planned for (-1: none)
  double planned_at = 0.0;       ///< [s] when the search began
  int missing = 0;               ///< gone trolleys not found again, when last counted
  std::vector<Vec2> viewpoints;  ///< where to look from (map frame)
  std::vector<char> looked;      ///< per viewpoint: looked from, or driven to
};

/// Where the robot was, one sample per control period (IsStuck reads it).
class MotionHistory {
 public:
  void add(double t, const Vec2& p) { samples_.push_back({t, p}); }
  /// The time since which the robot has stayed within `radius` of where it
  /// is now: the last sample farther than that, else the first sample.
  /// Negative when there is no sample.
  double stillSince(double radius) const;
  bool empty() const { return samples_.empty(); }
  const Vec2& latest() const { return samples_.back().second; }

 private:
  std::vector<std::pair<double, Vec2>> samples_;
};

class MissionContext {
 public:
  MissionContext(hw::Robot& robot, const RobotModel& model, const world_model::WorldModelOptions& world_model,
                 const skills::SkillsOptions& skills, const MissionInputs& inputs);

  hw::Robot& robot;  ///< the executive senses and drives through it; the nodes see only its gripper
  const RobotModel model;
  const skills::SkillsOptions skills;
  const MissionInputs inputs;
  world_model::HybridMapper mapper;
  skills::TrolleyRegistry trolleys;
  skills::TargetSelector selector;
  skills::TargetMemory memory;  ///< given up, failed, visited, put off: what the selector skips
  skills::Navigator navigator;
  /// The odometry's frame to the map's (scan matching against the drift): the executive reads every pose through it.
  Localizer localizer;

  // Set by the executive every control period.
  double now = 0.0;
  double start_time = 0.0;  ///< [s] when the mission started (MissionTimeElapsed)
  skills::VehicleState state;
  std::vector<int> trolleys_in_view;  ///< confirmed trolleys the camera sees now (state kSeen)
  MotionHistory motion;

  // Kept by the nodes.
  int held_trolley = -1;  ///< the trolley in the gripper
  /// The held trolley's centre in the base frame: where the grasp put it by
  /// the estimates of the trolley and the robot at that moment (nominal:
  /// the handle at the gripper, heading with the robot).
  Pose2 held_load;
  std::vector<Polygon2> safety_ignore;  ///< returns inside these do not stop the robot (the trolley approached)
  /// The safety guard stopped the final approach with the approached
  /// trolley's frame manipulation.approach_contact ahead (ApproachTrolley: arrived).
  bool approach_touch = false;
  std::vector<MissionEvent> events;
  TrolleySearch search;                   ///< the search for moved trolleys
  std::vector<double> selection_ms;       ///< wall clock, statistics only
  std::vector<int64_t> selection_work;    ///< work units of each selection on the workers (W's calibration)
  std::vector<skills::Target> last_tour;  ///< the newest selection's TSP-PC tour, in order (the ROS views)
  std::string active_node;                ///< the running leaf's path (for the terminal)
  EventSink* sink = nullptr;              ///< where events and traces go as they happen (null: kept only)
  Workers* workers = nullptr;  ///< the executive's, while it runs (null: nodes select and plan in their tick)

  bool holding() const { return held_trolley >= 0; }
  /// The gripper holds trolley `id`, estimated at `pose` (map frame) when it
  /// closed: held_load from it, or the nominal one when the estimate puts
  /// the handle farther from the gripper than the gripper's tolerances (an
  /// estimate that wrong says nothing about where the load is).
  void takeHeld(int id, const Pose2& pose);
  /// The nominal held_load: the handle at the gripper, heading with the robot.
  Pose2 nominalHeldLoad() const;
  /// The held trolley is put down where the gripper holds it: known there
  /// from then on (and where it was found, kept for the report); the
  /// gripper's trolley is none. Returns it (null when it is not known).
  skills::KnownTrolley* putDownHeld();
  /// Where the gripper holds a load now: its centre and heading (held_load
  /// from the robot's pose).
  Pose2 heldLoadPose() const;
  /// Whether any frontier cell lies within r of p.
  bool frontierNear(const Vec2& p, double r) const;
  /// Frontier pieces that are still exploration targets (inside the area, not given up).
  int openFrontiers() const;
  /// Proposals not yet judged and not given up.
  int pendingProposals() const;
  /// Confirmed trolleys not yet collected nor given up.
  int trolleysLeft() const;
  /// Nothing left to explore, inspect or collect, and the gripper empty.
  bool explorationFinished() const;
  /// Records an event (and tells the sink).
  void log(const std::string& what);
  /// Whether the sink wants traces; trace() sends one.
  bool tracing() const { return sink && sink->tracing(); }
  void trace(const std::string& line) {
    if (sink) sink->trace(line);
  }
  /// The footprint of a trolley at `pose` (centre, heading), grown by `margin`.
  Polygon2 trolleyFootprint(const Pose2& pose, double margin) const;
};

}  // namespace trolleybot::nodes
