#pragma once
/// Where the robot's footprint fits on the hybrid map: the clearance at a
/// pose, a free pose near a point, a viewpoint of a target, and whether a
/// path became blocked. One checker (a HybridAStar's distance field and
/// covering circles) built once per map version and load state and shared
/// by everything that asks on that map; cheap to copy before its first use,
/// so a job on a worker has its own for its own snapshot of the map.

#include <memory>
#include <optional>
#include <vector>

#include "common/robot_model.h"
#include "common/work_meter.h"
#include "skills/planning/hybrid_astar.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::skills {

/// The footprint geometry of the robot, with the held load when `holding`.
VehicleGeometry vehicleGeometryOf(const RobotModel& robot, bool holding);

/// The work units (WorkMeter) of building a checker on `grid`: its cells
/// over kCellsPerWorkUnit, so that one unit costs about what one search
/// expansion does (docs/PERFORMANCE.md, "The worker model").
int64_t checkerWork(const OccupancyGrid2D& grid);
constexpr int64_t kCellsPerWorkUnit = 200;
/// [m] how far bodyClearance looks (beyond: at least this).
constexpr double kLocalReach = 1.0;
/// The work units of one footprint query.
constexpr int64_t kQueryWork = 1;

class FreeSpace {
 public:
  FreeSpace(const RobotModel& robot, const HybridAStarOptions& planning);
  FreeSpace(const FreeSpace& other) : FreeSpace(other.robot_, other.planning_) {}
  /// Checkers built from now on add their work to `meter` (null: none).
  void setMeter(WorkMeter* meter) { meter_ = meter; }

  /// The footprint's clearance at `pose` on `map` (negative: inside).
  double clearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const;
  /// The body rectangle's own clearance (HybridAStar::bodyClearance): what
  /// a straight move near obstacles checks, where the circles bulge. Up to
  /// kLocalReach, from a search around the body (no checker is built: the
  /// control loop's thread may ask).
  double bodyClearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const;
  /// The nearest pose to `target` within [r_min, r_max] whose footprint
  /// keeps the margin on `map`, facing `target` (or `heading` when given);
  /// nothing when none is free.
  std::optional<Pose2> freePoseNear(const world_model::HybridMap& map, const Vec2& target, double r_min, double r_max,
                                    bool holding, const std::optional<double>& heading = std::nullopt) const;
  /// A pose to look at `target` from (a frontier the robot could not drive
  /// to): within [r_min, r_max] of it, keeping the margin, facing it, with a
  /// line of sight to it over known free cells of the band layer. The most
  /// open such pose (clearance in 0.1 m steps, up to 0.6 m), the nearest to
  /// `from` among equally open ones; nothing when there is none.
  std::optional<Pose2> viewpointNear(const world_model::HybridMap& map, const Vec2& target, const Vec2& from,
                                     double r_min, double r_max, bool holding) const;
  /// From the path's pose nearest `robot` on (skipping the next three), a
  /// footprint that now touches something on `map`: the re-plan check, and a
  /// result's check against a newer map. From searches around the covering
  /// circles (no checker is built: the control loop's thread asks).
  /// Where: the first such pose, how far along the path from the robot's
  /// nearest pose, and the covering circle that touches.
  struct Block {
    size_t index = 0;         ///< into the path
    Pose2 pose;               ///< the path's pose there
    double ahead_m = 0;       ///< along the path from the pose nearest the robot
    Vec2 circle{0.0, 0.0};    ///< the touching circle's centre
    double overlap_m = 0;     ///< how far into it the nearest obstacle reaches
    Vec2 obstacle{0.0, 0.0};  ///< the nearest blocking cell's centre
    bool unknown = false;     ///< that cell is unknown or outside the grid (not occupied)
  };
  std::optional<Block> pathBlocked(const world_model::HybridMap& map, const std::vector<PathPose>& path,
                                   const Pose2& robot, bool holding) const;
  /// The (rear-axle) pose heading `yaw` whose footprint's middle is at `p`.
  Pose2 poseWithMiddleAt(const Vec2& p, double yaw, bool holding) const;

 private:
  const HybridAStar& checker(const world_model::HybridMap& map, bool holding) const;

  RobotModel robot_;
  HybridAStarOptions planning_;
  WorkMeter* meter_ = nullptr;
  mutable std::unique_ptr<HybridAStar> cached_;
  mutable int cached_version_ = -1;
  mutable int cached_layouts_ = -1;
  mutable bool cached_holding_ = false;
};

}  // namespace trolleybot::skills
