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
/// A band hit on a cell the layer held free (two misses' worth below 0.5),
/// whose eight neighbours are known and free or moved, marks the cell moved,
/// stamped with the scan's time; each later hit
/// renews the stamp, and a cell the beams clear again (to two misses' worth
/// below 0.5: a moving edge's cells see hits and misses by turns) is no
/// longer moved. A
/// moved cell whose stamp is `forget_moved_after` old is forgotten: free by
/// one miss (at most). A person who waited in a held load's shadow, or walked where
/// the robot then left beyond range, leaves nothing behind for long. A
/// wall's face is never moved (the cells behind it are never seen free),
/// nor what stands against one.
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
  /// The band's occupied cells whose centres lie inside `area`, and those of
  /// them that a beam had found free within `near_range` at least `after`
  /// seconds before their first hit: something was put there on floor the
  /// robot had seen bare (a trolley someone moved). A trolley that stood
  /// there all along is hit when first seen free, or before (the scans that
  /// pass through its frame see it too). A cell forgotten or cleared is hit
  /// anew.
  struct Appearance {
    int occupied = 0, appeared = 0;
  };
  Appearance appearedInside(const Polygon2& area, double after) const;
  /// Per cell of `like` (any grid; a cell outside the layers counts as not
  /// seen): 1 where no beam passed or ended within `near_range` of the
  /// sensor at or after the scan stamp `since`. A trolley someone moved
  /// before `since` stands nowhere else: on floor seen from near since, the
  /// LiDAR would have hit it and made it a proposal.
  std::vector<uint8_t> notSeenNearSince(double since, const OccupancyGrid2D& like) const;
  /// Band cells marked moved now, and forgotten so far.
  int movedCells() const { return static_cast<int>(moved_cells_.size()); }
  long forgotten() const { return forgotten_; }

  /// The whole state, for saving and restoring (restore checks the sizes).
  struct State {
    Vec2 origin{0.0, 0.0};
    int width = 0, height = 0, scans = 0;
    std::vector<float> band, walls;
    std::vector<uint8_t> seen, near;
    std::vector<float> top;         ///< [m] the highest band return per cell (-inf: none); empty: none anywhere
    std::vector<float> moved;       ///< [s] per cell: its moved stamp (-inf: not moved); empty: none anywhere
    std::vector<float> free_since;  ///< [s] per cell: first seen free from near (+inf: never); empty: unknown
    std::vector<float> first_hit;   ///< [s] per cell: first band hit since cleared (+inf: none); empty: unknown
    std::vector<float> near_last;   ///< [s] per cell: last seen from near (-inf: never); empty: unknown
    double last_stamp = 0.0;        ///< [s] the last scan's
    double epoch = 0.0;             ///< [s] the stamps per cell are from this (the first scan's stamp)
    long forgotten = 0;
  };
  State state() const;
  /// False (nothing changes) when the sizes do not match width x height.
  bool restore(State s);

 private:
  OccupancyGrid2D layer(const std::vector<float>& logodds) const;
  /// Calls `fn` with the index of each cell whose centre lies inside `area`.
  void forCellsInside(const Polygon2& area, const std::function<void(size_t)>& fn) const;
  /// Grows the grid (keeping what it holds) to contain [lo, hi].
  void ensure(const Vec2& lo, const Vec2& hi);
  /// Forgets the moved cells whose stamp is older than `now` less forget_moved_after.
  void forgetMoved(double now);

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
  std::vector<float> moved_;                    ///< [s] per cell: its moved stamp (-inf: not moved)
  std::vector<int32_t> moved_cells_;            ///< the moved cells, by index, in the order they were marked
  std::vector<float> free_since_;               ///< [s] per cell: first seen free within near_range (+inf: never)
  std::vector<float> first_hit_;  ///< [s] per cell: first band hit since forgotten or cleared (+inf: none)
  std::vector<float> near_last_;  ///< [s] per cell: the last scan that saw it within near_range (-inf: never)
  double last_stamp_ = 0.0;       ///< [s] the last scan's (clearArea's cells are free since then)
  double epoch_ = 0.0;            ///< [s] the per-cell stamps count from this: the first scan's
  long forgotten_ = 0;
  int scans_ = 0;
};

}  // namespace trolleybot::world_model
