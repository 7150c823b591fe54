#pragma once
/// Hybrid A* (Dolgov, Thrun, Montemerlo & Diebel 2010) for the kinematic
/// bicycle: a search over (x, y, θ) cells with heading bins whose edges are
/// arcs the vehicle can drive (forward and, penalised, reverse), a heuristic
/// max(Reeds–Shepp length without obstacles, 2D shortest path with them),
/// and an analytic Reeds–Shepp (or Dubins) shot to the goal whenever it is
/// collision-free. The footprint, covered by circles, keeps a clearance
/// margin from every blocked cell. Bounded by an expansion count, never a
/// clock; it never throws for an unreachable goal.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/occupancy_grid.h"
#include "common/work_meter.h"
#include "skills/planning/distance_field.h"
#include "skills/planning/path.h"
#include "skills/planning/path_smoother.h"
#include "skills/planning/vehicle.h"

namespace trolleybot::skills {

struct HybridAStarOptions {
  double xy_resolution = 0.2;  ///< [m] search cells
  int heading_bins = 72;       ///< 5° each
  double step = 0.3;           ///< [m] arc length of one motion primitive
  int steer_samples = 5;       ///< steering angles from -max to +max
  /// The fraction of the vehicle's steering limit the paths use: the rest is
  /// the controller's, to correct errors on the tightest curves.
  double steer_fraction = 0.85;
  bool allow_reverse = true;
  double reverse_penalty = 2.0;       ///< cost factor of reversing
  double switch_penalty = 2.0;        ///< [m] added at a change of direction
  double steer_penalty = 0.1;         ///< [m/rad] per metre driven with the wheel turned
  double steer_change_penalty = 0.2;  ///< [m/rad] per change of the steering angle
  double clearance_margin = 0.10;     ///< [m] kept between the footprint and obstacles
  bool unknown_blocks = true;         ///< unknown cells are obstacles
  int analytic_every = 4;             ///< try the Reeds–Shepp shot every N expansions
  /// f = g + w·h: w > 1 trades optimality (paths at most w times the best
  /// under the heuristic's model) for far fewer expansions (weighted A*).
  double heuristic_weight = 1.5;
  /// [m] within this 2D distance of the goal the heuristic also takes the
  /// Reeds–Shepp length (farther it only costs time: 0 never, ∞ always).
  double analytic_heuristic_radius = 8.0;
  int64_t max_expansions = 200000;  ///< the budget (deterministic)
  /// A start the covering circles find blocked (they bulge 0.2 m past the
  /// bumpers: a robot that drove up to a chair is "inside" it) may be left
  /// by states whose body rectangle stays `escape_margin` clear and whose
  /// circles come no nearer to anything than the start's do (or, when they
  /// are clear there and only the margin blocks the start, no nearer than
  /// touching: a car turning away from a wall swings its rear in). A body
  /// nearer than that at the start (backed up to a wall: on a 10 cm grid a cell
  /// turned against the body pokes its corner past the bumper) sets the
  /// floor at its own clearance instead, as long as the body shrunk by half
  /// a cell is clear (it touches, it does not overlap). Off: such a start is
  /// kStartBlocked. Such states are allowed only within `escape_radius` of
  /// the start (the rear axle's distance): beyond it the path keeps the
  /// margin, and the 2D heuristic's mask is relaxed only there.
  bool escape_blocked_start = false;
  double escape_margin = 0.02;   ///< [m]
  double escape_radius = 2.0;    ///< [m]
  PathSmootherOptions smoother;  ///< applied to every path found (iterations 0: off)
  bool isValid(std::string* why) const;
};

struct PlanResult {
  enum class Status { kFound, kNoPath, kBudgetExhausted, kStartBlocked, kGoalBlocked };
  Status status = Status::kNoPath;
  std::string reason;
  std::vector<PathPose> path;  ///< from the start to the goal, about every 0.1 m
  double length = 0.0;         ///< [m]
  double min_clearance = 0.0;  ///< [m] between the footprint and the nearest obstacle along the path
  int64_t expansions = 0;
  bool analytic = false;      ///< ended with the Reeds–Shepp shot
  int smoothed_segments = 0;  ///< direction segments the smoother changed
  /// kNoPath before the search: the corridor the start lies in is smaller
  /// than the goal's (the robot is boxed in, not the goal cut off).
  bool start_boxed_in = false;
  bool found() const { return status == Status::kFound; }
};
const char* toString(PlanResult::Status s);

class HybridAStar {
 public:
  /// Throws InputError for invalid options or geometry.
  HybridAStar(const OccupancyGrid2D& grid, const VehicleGeometry& vehicle, const HybridAStarOptions& options = {});
  ~HybridAStar();
  HybridAStar(HybridAStar&&) noexcept;

  /// With `any_heading` the goal is a position: the path ends within half a
  /// cell of it with whatever heading is cheapest (an exploration goal,
  /// where a 360° LiDAR does not care), the analytic shot aims at it
  /// straight from each node, and the goal's own yaw only says which
  /// footprint is checked there first.
  /// `meter` (optional) counts the expansions as they happen and stops the
  /// search when cancelled (kBudgetExhausted, "cancelled").
  PlanResult plan(const Pose2& start, const Pose2& goal, bool any_heading = false, WorkMeter* meter = nullptr) const;

  /// [m] between the footprint at `pose` and the nearest obstacle (negative
  /// when it overlaps one), from the covering circles.
  double footprintClearance(const Pose2& pose) const;
  /// [m] between the body's rectangle itself and the nearest obstacle,
  /// sampled along its outline every 5 cm (tighter than the circles, slower);
  /// 0 when the outline touches a blocked cell. `inset` > 0 measures the
  /// rectangle shrunk by that much on every side instead.
  double bodyClearance(const Pose2& pose, double inset = 0.0) const;
  const DistanceField& distanceField() const { return field_; }
  const HybridAStarOptions& options() const { return options_; }
  const VehicleGeometry& vehicle() const { return vehicle_; }
  /// [m] the paths' smallest turning radius (steer_fraction of the limit).
  double turningRadius() const { return vehicle_.wheelbase / std::tan(planning_steer_); }

 private:
  struct Impl;
  VehicleGeometry vehicle_;
  HybridAStarOptions options_;
  DistanceField field_;
  CoveringCircles circles_;
  double planning_steer_ = 0.0;  ///< [rad] the steering limit of the paths
  std::unique_ptr<Impl> impl_;
};

}  // namespace trolleybot::skills
