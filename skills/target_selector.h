#pragma once
/// Target selection (paper Sec. IV-A-C). A trolley the camera sees now is
/// the goal at once. Otherwise the targets are gathered —
///   T1: pending proposals, at their viewpoints v_i on the segment from the
///       centroid c_i towards the robot r, λ2·min(d_range, |c_i r|) from
///       c_i (Eq. 6), and confirmed trolleys not in view, at their
///       pre-grasp poses;
///   T2: frontier pieces in the robot's room when it is a separate room;
///   T3: frontier pieces in other separate rooms;
///   T4: frontier pieces in corridors (and outside every room) —
/// each with a goal pose whose footprint fits the map (targets that have
/// none, and those near a target that failed, are dropped), the path-cost
/// oracle's matrix between the robot and the goals (the way back to the
/// robot costs 0: an open tour), and the TSP-PC solved with every T_i
/// before every T_j (i < j), warm-started from the previous tour. The
/// first target of the tour is the next goal.
///
/// That is strategy `tsppc` (skills.targets.strategy). The baselines of the
/// exploration benchmark (docs/exploration.md) take the same candidates —
/// the same pre-filter, goal poses and path costs — and choose otherwise:
/// T1 the nearest by path first (they know no proposals), then among the
/// frontier pieces `frontier` the nearest by path, `greedy_seg` the nearest
/// in the robot's room while it has any, `explore_lite` the least
/// potential·distance − gain·size over whole frontiers, `fael` the first of
/// a tour maximising Σ gain·exp(−λ·t).

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skills/free_space.h"
#include "skills/mission_types.h"
#include "skills/planning/path_cost_oracle.h"
#include "skills/target_memory.h"
#include "skills/target_options.h"
#include "skills/tsp_pc_solver.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::skills {

struct SelectionInput {
  Pose2 robot;
  double now = 0.0;  ///< [s] trolleys put off until later are skipped before their time
  const world_model::HybridMap* map = nullptr;
  const std::vector<KnownTrolley>* trolleys = nullptr;
  std::vector<int> trolleys_in_view;  ///< ids the camera sees now
  /// The targets given up, failed and put off (frontiers given up are skipped, proposals given up or put off
  /// are skipped); null: none.
  const TargetMemory* memory = nullptr;
  const Polygon2* area = nullptr;  ///< frontiers outside it are skipped (MissionInputs::area); null or empty: none
  bool frontiers = true, proposals = true, trolleys_wanted = true;  ///< the kinds to consider
};

struct SelectionStats {
  int targets = 0;              ///< entered the TSP
  int dropped_no_goal = 0;      ///< no free goal pose
  int dropped_unreachable = 0;  ///< the oracle found no path
  int dropped_blacklisted = 0;
  int outside_area = 0;                 ///< frontier pieces outside the exploration area
  int groups[6] = {0, 0, 0, 0, 0, 0};   ///< per group T1..T5 (T5: small pockets, targets.pocket_area)
  std::vector<int> dropped_proposals;   ///< ids without a free viewpoint or a path to it
  std::vector<int> dropped_trolleys;    ///< ids without a path to the pre-grasp pose
  std::vector<Vec2> dropped_frontiers;  ///< frontier targets without a goal pose or a path
  double ms = 0.0;                      ///< wall clock (statistics only)
  double tour_cost = 0.0;
  std::vector<Target> tour;  ///< the TSP-PC tour's targets in order (empty: a trolley in view, or nothing)
  int oracle_rows = 0;       ///< tsppc: the path-cost searches this selection ran (cached rows not counted)
};

class TargetSelector {
 public:
  TargetSelector(const RobotModel& robot, const SkillsOptions& options);
  /// The next target; kind kNone when nothing is left to do.
  /// `geometry` answers the footprint queries on in.map; `meter` (optional)
  /// counts the work (the oracle's settled cells, footprint checks) and
  /// stops the selection early when cancelled (nothing selected).
  Target select(const SelectionInput& in, const FreeSpace& geometry, WorkMeter* meter = nullptr);
  /// The pre-grasp pose of a trolley (the gripper `pre_grasp_distance`
  /// behind its handle, facing along the trolley) and the grasp pose.
  Pose2 preGraspPose(const Pose2& trolley) const;
  Pose2 graspPose(const Pose2& trolley) const;
  const SelectionStats& lastStats() const { return stats_; }
  /// What the last select() would carry over to the next selections (the
  /// warm-start tour, explore_lite's goal bookkeeping) takes effect: the
  /// caller calls this when it takes the result, on its own thread. A
  /// selection cancelled on a worker is never committed, however far it got,
  /// so the next selection does not depend on thread timing.
  void commit();

 private:
  /// A target and the key that tells it from one selection to the next.
  struct Candidate {
    Target target;
    std::string key;
  };
  /// The nearest confirmed trolley the camera sees now, if wanted.
  std::optional<Target> trolleyInView(const SelectionInput& in) const;
  /// T1: proposals at their Eq. 6 viewpoints (or a free one near), with a line of sight.
  void proposalCandidates(const SelectionInput& in, const FreeSpace& geometry, std::vector<Candidate>* out);
  /// T1: confirmed trolleys at their pre-grasp poses.
  void trolleyCandidates(const SelectionInput& in, std::vector<Candidate>* out) const;
  /// T2-T4: frontier pieces by room, the nearest first, up to max_frontier_targets.
  void frontierCandidates(const SelectionInput& in, const FreeSpace& geometry, std::vector<Candidate>* out);
  /// The first target of the TSP-PC tour over `cands` (costs from the oracle; warm-started).
  Target firstOfTour(const SelectionInput& in, const std::vector<Candidate>& cands, WorkMeter* meter,
                     std::chrono::steady_clock::time_point t0);

  /// A baseline strategy's choice among `cands` (every strategy but tsppc).
  Target baselineChoice(const SelectionInput& in, const std::vector<Candidate>& cands, WorkMeter* meter,
                        std::chrono::steady_clock::time_point t0);
  /// explore_lite: the candidate of the frontier (8-connected pieces joined)
  /// of least cost; -1 when none.
  int exploreLiteChoice(const SelectionInput& in, const std::vector<Candidate>& cands,
                        const std::vector<size_t>& frontier_idx);
  /// fael: the first of the gain tour over the frontier candidates; fills stats_.tour.
  int faelChoice(const SelectionInput& in, const std::vector<Candidate>& cands, const std::vector<size_t>& frontier_idx,
                 const std::vector<double>& from_robot, WorkMeter* meter);
  /// Unknown cells within fael.gain_range of `p` that rays from it reach before a wall.
  int viewpointGain(const world_model::HybridMap& map, const Vec2& p, WorkMeter* meter) const;
  /// A candidate the oracle cannot reach, recorded in stats_.
  void recordUnreachable(const Candidate& c);
  /// The cost matrix of a tour over points (0 = the robot), by selection.tour_through_unknown.
  std::vector<double> tourCosts(const std::vector<Vec2>& points, WorkMeter* meter);
  void updateOracle(const world_model::HybridMap& map);

  RobotModel robot_;
  SkillsOptions options_;
  // explore_lite's goal bookkeeping (its progress timeout and blacklist).
  struct LiteState {
    Vec2 goal{0.0, 0.0};
    bool has_goal = false;
    double best_distance = 0.0, last_progress = 0.0;
    std::vector<Vec2> blacklist;
  };
  LiteState lite_, lite_next_;  ///< committed; the last selection's (commit())
  std::vector<std::string> next_tour_;
  PathCostOracle oracle_;
  /// The costs between targets when selection.tour_through_unknown (unknown cells passable).
  PathCostOracle tour_oracle_;
  int oracle_version_ = -1;
  TspPcSolver solver_;
  std::vector<std::string> last_tour_;  ///< target keys of the previous tour, in order (warm start)
  SelectionStats stats_;
};

}  // namespace trolleybot::skills
