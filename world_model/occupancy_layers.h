#pragma once
/// The 2D occupancy layers of the hybrid map, updated from each segmented
/// scan directly (issue #12 §1): no 3D ray casting on the per-scan path.
/// Every wall, non-architectural and floor return up to the top of the
/// robot's height band is a beam; its endpoint's (x, y) cell is cast in 2D
/// (Amanatides & Woo 1987) from the sensor's cell, one ray per endpoint cell
/// and scan (the lowest beam's) as OctoMap's discretized insertion does;
/// crossed cells get a miss,
/// endpoint cells a hit, in log-odds with OctoMap's default sensor model
/// (hit 0.7, miss 0.4, clamped to [0.12, 0.97]). Two layers:
///   - band:  hits from walls and obstacles inside [band_low, band_high] — the
///            planners' M_o;
///   - walls: hits from wall points only — the paper's M_o from P_walls, for
///            the layout and the frontiers.
/// A beam passing over a cell more than `pass_over_margin` above the highest
/// band return the cell ever had gives it no miss (it passed above the
/// obstacle there; OctoMap's 3D cast clears only the voxels above it too),
/// and a cell never hit none from a beam more than that above the sensor
/// (rising, it passed over whatever is lower). A cell is occupied above
/// probability 0.5, free below, unknown if no beam gave it a hit or a miss.
/// Deterministic: a function of the scans in order.

#include <cstdint>
#include <functional>
#include <vector>

#include "common/occupancy_grid.h"
#include "common/scan.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/options.h"

namespace trolleybot::world_model {

class OccupancyLayers {
 public:
  /// Throws InputError for invalid options.
  explicit OccupancyLayers(const OccupancyOptions& options);
  /// One segmented scan; false (and nothing changes) when its labels do not
  /// match it or its pose is not finite.
  bool insert(const Scan& scan, const SegmentedScan& segmented);
  /// The layers as occupancy grids (same origin and size).
  OccupancyGrid2D band() const { return layer(band_); }
  OccupancyGrid2D walls() const { return layer(walls_); }
  int scans() const { return scans_; }
  /// Per cell (same geometry): 1 where a beam passed or ended within
  /// `near_range` of the sensor — seen from near enough to find a trolley.
  const std::vector<uint8_t>& nearSeen() const { return near_; }
  /// Marks the cells whose centres lie inside `area` known and free in both
  /// layers (where a grasped trolley stood; the robot's own place).
  void clearArea(const Polygon2& area);
  /// Marks the band layer's occupied cells within `radius` of `centre`
  /// whose centres `free` accepts free (ClearMapAround: what a scan saw
  /// through at band height; the walls layer keeps what lies above the
  /// band, a lintel over a door); returns how many.
  int clearOccupied(const Vec2& centre, double radius, const std::function<bool(const Vec2&)>& free);

  /// The whole state, for saving and restoring (restore checks the sizes).
  struct State {
    Vec2 origin{0.0, 0.0};
    int width = 0, height = 0, scans = 0;
    std::vector<float> band, walls;
    std::vector<uint8_t> seen, near;
    std::vector<float> top;  ///< [m] the highest band return per cell (-inf: none); empty: none anywhere
  };
  State state() const;
  /// False (nothing changes) when the sizes do not match width x height.
  bool restore(State s);

 private:
  OccupancyGrid2D layer(const std::vector<float>& logodds) const;
  /// Grows the grid (keeping what it holds) to contain [lo, hi].
  void ensure(const Vec2& lo, const Vec2& hi);

  OccupancyOptions options_;
  Vec2 origin_{0.0, 0.0};
  int width_ = 0, height_ = 0;
  std::vector<float> band_, walls_;             ///< log-odds per cell
  std::vector<uint8_t> seen_;                   ///< touched by a beam
  std::vector<uint8_t> near_;                   ///< touched within near_range of the sensor
  std::vector<float> top_;                      ///< [m] the highest band return per cell (-inf: none)
  std::vector<int32_t> stamp_;                  ///< per cell: the scan that last marked it (de-duplication)
  std::vector<uint8_t> mark_;                   ///< per cell, this scan: 1 free, 2 band hit, 4 wall hit
  std::vector<int32_t> end_stamp_, end_index_;  ///< per cell: the scan whose endpoint it is, and which
  int scans_ = 0;
};

}  // namespace trolleybot::world_model
