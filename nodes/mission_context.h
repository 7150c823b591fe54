#pragma once
/// The world state a mission's BT nodes share (DESIGN.md: the hybrid map is
/// shared world state owned by the executive, not copied through the
/// blackboard): the mapper, the confirmed trolleys, the target selector, the
/// navigator that drives every control period, and what the executive
/// measured this period. Nodes read and change it; only the executive talks
/// to the robot's sensors and sends its commands.

#include <map>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "hw/robot.h"
#include "skills/mission_types.h"
#include "skills/navigator.h"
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

class MissionContext {
 public:
  MissionContext(hw::Robot& robot, const RobotModel& model, const world_model::WorldModelOptions& world_model,
                 const skills::SkillsOptions& skills, const MissionInputs& inputs);

  hw::Robot& robot;
  const RobotModel model;
  const skills::SkillsOptions skills;
  const MissionInputs inputs;
  world_model::HybridMapper mapper;
  skills::TrolleyRegistry trolleys;
  skills::TargetSelector selector;
  skills::Navigator navigator;

  // Set by the executive every control period.
  double now = 0.0;
  skills::VehicleState state;
  std::vector<int> trolleys_in_view;  ///< confirmed trolleys the camera sees now (state kSeen)

  // Kept by the nodes.
  int held_trolley = -1;                 ///< the trolley in the gripper
  std::vector<Vec2> blacklist;           ///< frontier targets given up (SelectionInput::blacklist)
  std::vector<Vec2> proposal_blacklist;  ///< proposals navigation failed to twice
  /// Blacklisted frontier targets that were never reached (navigation
  /// failed): tried again when nothing else is left (mission.frontier_retries).
  std::vector<Vec2> failed_frontiers;
  std::vector<std::pair<Vec2, int>> frontier_retries;  ///< places tried again, and how often
  /// Where the robot last moved 0.3 m from, and when (the stuck guard).
  Vec2 moved_from{0, 0};
  double moved_at = 0.0;
  bool stuck = false;                                 ///< targets that failed
  std::vector<std::pair<Vec2, int>> failures;         ///< places where navigation failed, and how often
  std::vector<std::pair<Vec2, int>> frontier_visits;  ///< places where a frontier target was done, and how often
  std::map<int, int> proposal_failures;  ///< per proposal: navigations to it that failed, selections that dropped it
  std::map<int, int> trolley_failures;   ///< per trolley: selections that found no path to it
  /// Proposals put off because no viewpoint was reachable yet: deferrals used, and the time before which they are
  /// skipped.
  struct PutOff {
    int deferrals = 0;
    double retry_after = -1.0;
  };
  std::map<int, PutOff> proposals_put_off;
  std::vector<Polygon2> safety_ignore;  ///< returns inside these do not stop the robot (the trolley approached)
  std::vector<MissionEvent> events;
  std::vector<double> selection_ms;  ///< wall clock, statistics only
  std::string active_node;           ///< the running leaf (for the terminal)

  bool holding() const { return held_trolley >= 0; }
  /// Whether any frontier cell lies within r of p.
  bool frontierNear(const Vec2& p, double r) const;
  /// Frontier pieces that are still exploration targets (not blacklisted).
  int openFrontiers() const;
  int pendingProposals() const;
  void log(const std::string& what);
  /// Counts a failure at p (failures within blacklist_radius are one place); returns the count there.
  int recordFailure(const Vec2& p);
  /// Counts a frontier target done at p (within blacklist_radius: one place); returns the count there.
  int recordFrontierVisit(const Vec2& p);
  /// How often the frontier given up at p was tried again (within blacklist_radius: one place).
  int frontierRetries(const Vec2& p) const;
  void recordFrontierRetry(const Vec2& p);
  /// The failures counted at p start again from none.
  void clearFailures(const Vec2& p);
  /// The footprint of a trolley at `pose` (centre, heading), grown by `margin`.
  Polygon2 trolleyFootprint(const Pose2& pose, double margin) const;
};

}  // namespace trolleybot::nodes
