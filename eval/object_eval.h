#pragma once
/// The hybrid map's objects scored against the simulator's ground truth
/// (issue #12 §5, `trolleybot eval objects WORLD --sweep`):
///
///  - proposal recall: a trolley the LiDAR saw outside the camera's frustum
///    — in some scan at least `min_points` (150) of its returns lay within
///    `near_range` (4 m) of the sensor while its centre was outside the
///    camera's range and angle — must have a tracked proposal within
///    `match_distance` of its centre at the end;
///  - false proposals: tracks farther than `match_distance` from every
///    trolley, per 200 m² of explored floor (known free cells of the band
///    layer);
///  - obstacle layer vs the ground-truth obstacles (every solid that is not
///    a wall, stands on the floor and reaches into the robot's height band),
///    rasterised at `raster` m: precision = share of the layer's area on a
///    ground-truth obstacle or trolley (grown by one raster cell: the
///    sensor's noise), recall = share of the area of the obstacles the LiDAR
///    saw (at least `min_points` returns from within `near_range` over the
///    sweep) that the layer (grown by one cell) covers.

#include <memory>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "hw/sim/lidar.h"
#include "hw/sim/world.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::eval {

struct ObjectEvalOptions {
  int min_points = 150;
  double near_range = 4.0;                 ///< [m]
  double match_distance = 0.6;             ///< [m] proposal centroid to trolley centre
  double raster = 0.05;                    ///< [m] cell of the area comparison
  double band_low = 0.1, band_high = 1.2;  ///< [m] the robot's height band
};

/// Watches a sweep's scans: which trolleys and obstacles the LiDAR saw, and how.
class ObjectVisibilityMonitor {
 public:
  ObjectVisibilityMonitor(const hw::sim::World& world, const RobotModel& robot, const ObjectEvalOptions& options = {});
  ~ObjectVisibilityMonitor();
  /// One scan with its ground-truth labels, the robot's base pose then, and
  /// the trolleys' poses then.
  void observe(const hw::sim::SimScan& scan, const Pose2& base, const std::vector<Pose2>& trolleys);

  struct TrolleySight {
    int best_points = 0;           ///< most returns within near_range in one scan
    bool outside_frustum = false;  ///< seen by the rule while outside the camera's view
    int best_points_outside = 0;   ///< most such returns while outside
  };
  const std::vector<TrolleySight>& trolleys() const { return trolleys_; }
  /// Per ground-truth obstacle (index into obstacles()): returns from within near_range over the sweep.
  const std::vector<int>& obstaclePoints() const { return obstacle_points_; }
  /// The ground-truth obstacles: indices into world.solids.
  const std::vector<int>& obstacles() const { return obstacles_; }
  const ObjectEvalOptions& options() const { return options_; }
  const hw::sim::World& world() const { return world_; }
  /// The raster of obstacle indices + 1 (0: none), grown by one cell.
  struct Raster;
  const Raster& raster() const { return *raster_; }

 private:
  const hw::sim::World& world_;
  RobotModel robot_;
  ObjectEvalOptions options_;
  std::vector<int> obstacles_;
  std::vector<int> obstacle_points_;
  std::vector<TrolleySight> trolleys_;
  std::unique_ptr<Raster> raster_;
};

struct TrolleyProposalRow {
  int trolley = 0;
  Vec2 centre{0, 0};
  int best_points = 0, best_points_outside = 0;
  bool counted = false;   ///< seen by the LiDAR outside the frustum (the recall's denominator)
  int proposal = -1;      ///< id of the track matched to it (-1: none)
  double distance = 0.0;  ///< track centroid to centre [m]
};

struct ObjectScore {
  int trolleys_counted = 0, trolleys_proposed = 0;
  double proposal_recall = 1.0;
  int false_proposals = 0;
  double explored_m2 = 0.0;
  double false_per_200m2 = 0.0;
  double layer_m2 = 0.0, layer_on_truth_m2 = 0.0;  ///< the layer's area, and of it on a true obstacle
  double truth_m2 = 0.0, truth_covered_m2 = 0.0;   ///< the seen obstacles' area, and of it covered
  double obstacle_precision = 1.0, obstacle_recall = 1.0;
  int obstacles_counted = 0, obstacles_total = 0, layer_polygons = 0;
  std::vector<TrolleyProposalRow> rows;
  /// The layer's polygons with more than 0.1 m² off every true obstacle, one
  /// line each (id, centre, area, false area, sightings, first/last seen).
  std::vector<std::string> false_obstacles;
};

/// Scores the map at the end of the sweep the monitor watched; `trolleys`:
/// their poses at the end.
ObjectScore scoreObjects(const world_model::HybridMap& map, const ObjectVisibilityMonitor& monitor,
                         const std::vector<Pose2>& trolleys);

}  // namespace trolleybot::eval
