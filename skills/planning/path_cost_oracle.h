#pragma once
/// Collision-free path lengths between many targets, for target selection's
/// TSP-PC cost matrix (paper Sec. IV-C): one Dijkstra per target on a coarse
/// grid of the cells the robot's centre line may cross (clearance of half its
/// width plus the margin), 16-connected (within about 3 % of the Euclidean
/// length in the open), stopped as soon as every target is settled. Rows are
/// cached by source cell until the grid changes.

#include <cstdint>
#include <limits>
#include <map>
#include <vector>

#include "common/occupancy_grid.h"
#include "common/option_table.h"
#include "common/work_meter.h"
#include "skills/planning/vehicle.h"

namespace trolleybot::skills {

struct PathCostOptions {
  double resolution = 0.2;         ///< [m] of the oracle's grid
  double clearance_margin = 0.10;  ///< [m] as the planner's
  double snap_radius = 1.0;        ///< [m] a target off the passable cells is moved to the nearest within this
  bool unknown_blocks = true;
  bool isValid(std::string* why) const;
};
/// Its option table (the one range check; PathCostOracle throws InputError otherwise).
const OptionTable<PathCostOptions>& pathCostOptionTable();

class PathCostOracle {
 public:
  PathCostOracle(const VehicleGeometry& vehicle, const PathCostOptions& options = {});
  /// A new map: the cached rows are dropped.
  void setGrid(const OccupancyGrid2D& grid);
  /// costs[i * n + j]: the path length [m] from points[i] to points[j]
  /// (symmetric); infinity when no path joins them or a point has no passable
  /// cell near it.
  /// `meter` (optional) counts the cells the searches settle.
  std::vector<double> costMatrix(const std::vector<Vec2>& points, WorkMeter* meter = nullptr);
  /// The path lengths [m] from `from` to each of `points` (one search: a
  /// greedy choice needs no matrix); infinity as in costMatrix.
  std::vector<double> costsFrom(const Vec2& from, const std::vector<Vec2>& points, WorkMeter* meter = nullptr);
  /// Rows computed since the last setGrid (the rest came from the cache).
  int64_t rowsComputed() const { return rows_computed_; }

 private:
  int cellOf(const Vec2& p) const;  ///< the passable cell for p (snapped), -1 if none
  struct Row;
  /// The cached row for source if it serves these targets, else null.
  const Row* cached(int source, const std::vector<int>& targets) const;
  /// One Dijkstra (Dial's bucket queue) from source until every target is settled.
  Row computeRow(int source, const std::vector<int>& targets) const;

  VehicleGeometry vehicle_;
  PathCostOptions options_;
  Vec2 origin_{0.0, 0.0};
  int width_ = 0, height_ = 0;
  std::vector<uint8_t> passable_;
  struct Row {
    std::vector<float> dist;  ///< [m] per cell; inf where not settled
    bool complete = false;    ///< the search ran out: inf means unreachable
    int64_t settled = 0;      ///< cells settled (the search's work)
  };
  std::map<int, Row> rows_;  ///< by source cell
  int64_t rows_computed_ = 0;
};

}  // namespace trolleybot::skills
