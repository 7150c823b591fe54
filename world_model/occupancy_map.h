#pragma once
/// The occupancy layer of the hybrid map (paper Sec. III-B; DESIGN.md stage
/// 3, first half): segmented scans update a 3D OctoMap (walls and
/// non-architectural points occupied, the beams to them and to the floor
/// free), projected to the 2D grid M_o (occupied / free / unknown) over the
/// robot's height band; frontier cells are free cells next to unknown ones.
/// Only returns up to the top of the band are cast (M_o is all the 3D map is
/// used for so far). OctoMap stays inside the .cpp (pimpl).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/occupancy_grid.h"
#include "common/scan.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/options.h"

namespace trolleybot::world_model {

/// M_o is a common::OccupancyGrid2D, the type the planners read too.
using ::trolleybot::Cell;
using ::trolleybot::OccupancyGrid2D;

/// Frontier cells (free, 4-adjacent to unknown, not adjacent to occupied
/// cells on the unknown side), grouped 8-connected.
struct FrontierCluster {
  std::vector<Vec2> cells;  ///< cell centres
  Vec2 centroid{0.0, 0.0};
};
std::vector<FrontierCluster> findFrontiers(const OccupancyGrid2D& grid, int min_cells = 3);

/// The marked cells of `grid` (one flag per cell) grouped 8-connected, in
/// scan order; clusters of fewer than `min_cells` dropped.
std::vector<FrontierCluster> clusterMarkedCells(std::vector<uint8_t> mark, const OccupancyGrid2D& grid, int min_cells);

/// Splits each cluster along its principal axis into pieces no longer than
/// `max_length` (`world_model.frontiers.split_length`, 2 m), so that a long
/// frontier gives several exploration targets (paper Sec. IV-A). Each piece's
/// centroid is replaced by its cell nearest to the centroid: a target on the
/// frontier, also for a curved one.
std::vector<FrontierCluster> splitFrontiers(const std::vector<FrontierCluster>& clusters, double max_length);

class OccupancyMap {
 public:
  /// Throws InputError for invalid options.
  explicit OccupancyMap(const OccupancyOptions& options);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  /// Integrates one segmented scan (its label per point). A scan whose
  /// labels do not match it, or with a non-finite pose, is ignored (returns
  /// false); never throws for bad data.
  bool insert(const Scan& scan, const SegmentedScan& segmented);
  /// M_o over the known part of the map. Incremental: only the cells in the
  /// box of the beams inserted since the last call are recomputed.
  const OccupancyGrid2D& project();
  size_t leafCount() const;
  int scans() const { return scans_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  OccupancyOptions options_;
  int scans_ = 0;
  OccupancyGrid2D grid_;
  bool dirty_ = false;
  Vec2 dirty_lo_{0.0, 0.0}, dirty_hi_{0.0, 0.0};
};

}  // namespace trolleybot::world_model
