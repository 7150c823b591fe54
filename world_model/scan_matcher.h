#pragma once
/// Scan-to-map matching: where the LiDAR is, found by fitting a scan to the
/// mission's own walls layer, so that the map and the dock stay where they
/// are while the odometry drifts (issue #34; DESIGN.md's FAST-LIO odometry
/// drifts by ~1 % of the distance and a fraction of a degree a minute).
///
/// A correlative scan matcher (Olson, "Real-time correlative scan
/// matching", ICRA 2009): the scan's wall-height returns, projected to the
/// floor, are scored against a likelihood field of the walls layer (a
/// Gaussian of the distance to the nearest wall cell) over a grid of poses
/// around the guess — every heading step, every x/y offset — then again on
/// a finer grid around the best. The poses that score nearly as well as the
/// best say how well the match is constrained: along a featureless corridor
/// they spread along it, and the correction keeps only the directions in
/// which they do not (the spread's eigen-directions), so that a corridor
/// never drags the robot along its axis. Walls only: people, trolleys and
/// furniture that moved are in the scan but not in the field, and only
/// lower the score.

#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/occupancy_grid.h"
#include "common/scan.h"

namespace trolleybot::world_model {

struct ScanMatchOptions {
  double search_xy = 0.3;     ///< [m] the search's half-width around the guess
  double search_yaw = 0.035;  ///< [rad] the search's half-width in heading (2°)
  double step_xy = 0.05;      ///< [m] the coarse grid (the fine one is a quarter of it)
  double step_yaw = 0.0044;   ///< [rad] (0.25°)
  double sigma = 0.1;         ///< [m] the likelihood field's fall-off
  double min_height = 0.5;    ///< [m] above the floor: returns used (wall height, over furniture)
  double max_height = 1.9;    ///< [m]
  int max_points = 180;       ///< returns used, evenly by bearing
  double min_inliers = 0.45;  ///< of those, within 1.5 cells of a wall at the best pose
  double ambiguity = 0.03;    ///< poses within this fraction of the best score count as as good
  double max_spread = 0.06;   ///< [m] a direction in which such poses spread wider is not corrected
};

struct ScanMatch {
  bool ok = false;
  Pose2 pose;                ///< the sensor's pose found (the guess where a direction was not constrained)
  Pose2 best;                ///< the best-scoring pose on the grid
  double score = 0.0;        ///< mean likelihood at `best`, in [0, 1]
  double guess_score = 0.0;  ///< the same at the guess
  double inliers = 0.0;      ///< fraction of the points near a wall at `best`
  int points = 0;
  bool constrained_x = false, constrained_y = false;  ///< in the map frame (both: a point fix)
  std::string why;                                    ///< why not ok
};

/// The result of a search over the whole field (ScanMatcher::matchGlobally).
struct GlobalScanMatch {
  bool ok = false;
  Pose2 best;                    ///< the best-scoring sensor pose, on the field's cells and the heading step
  double score = 0.0;            ///< its mean likelihood (each return at its nearest cell), in [0, 1]
  Pose2 runner_up;               ///< the best pose at least `separation` from `best`
  double runner_up_score = 0.0;  ///< 0 when there is none
  int points = 0;
  int64_t evaluations = 0;  ///< returns looked up in a field (the search's work)
  std::string why;          ///< why not ok
};

class ScanMatcher {
 public:
  explicit ScanMatcher(const ScanMatchOptions& options = {}) : options_(options) {}
  /// Rebuilds the likelihood field from `walls` (the map's walls layer).
  void setMap(const OccupancyGrid2D& walls);
  bool hasMap() const { return width_ > 0; }
  /// Only the cells within `radius` of `centre` (the LiDAR's reach around
  /// the robot, with a margin): the field's cost is the window's, not the
  /// building's. Points outside the window score nothing.
  void setMap(const OccupancyGrid2D& walls, const Vec2& centre, double radius);
  /// Matches `scan` around `guess` (its sensor's pose in the map frame).
  ScanMatch match(const Scan& scan, const Pose2& guess) const;
  /// Where in the whole field's window the scan fits best, with no guess
  /// (a robot put down anywhere in its own map): every heading `yaw_step`
  /// apart, every cell for the sensor, by branch and bound over max-pooled
  /// copies of the likelihood field (Hess, Kohler, Rapp and Andor,
  /// "Real-Time Loop Closure in 2D LIDAR SLAM", ICRA 2016, Sec. V: a node
  /// covering 2^k × 2^k cells is bounded by the field's maximum over each
  /// return's 2^k × 2^k window). Then the same search for the best pose at
  /// least `separation` [m] from it: when that one scores nearly as well,
  /// the building looks the same from both (a symmetric room) and the fix
  /// is not unique. Refine `best` with match().
  GlobalScanMatch matchGlobally(const Scan& scan, double yaw_step, double separation) const;
  /// The highest return between min_height and max_height of each column,
  /// on the floor plane, in the sensor's frame (a wall over low clutter).
  std::vector<Vec2> wallReturns(const Scan& scan) const;
  /// [m] from `p` (map frame) to the nearest wall cell of the field's
  /// window; infinity outside it.
  double wallDistance(const Vec2& p) const;

 private:
  /// wallReturns(), max_points of them evenly by bearing.
  std::vector<Vec2> wallPoints(const Scan& scan) const;
  void buildField(const OccupancyGrid2D& walls, int x0, int y0, int w, int h);
  double scoreAt(const std::vector<Vec2>& pts, const Pose2& p, int* inliers) const;
  ScanMatchOptions options_;
  Vec2 origin_{0.0, 0.0};
  double resolution_ = 0.1;
  int width_ = 0, height_ = 0;
  std::vector<float> field_;  ///< likelihood per cell
  std::vector<float> dist_;   ///< [cells] to the nearest wall cell
};

}  // namespace trolleybot::world_model
