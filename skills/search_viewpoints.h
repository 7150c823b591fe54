#pragma once
/// Where to look from for something that moved within the explored floor:
/// a trolley someone moved after it was seen is somewhere on floor the map
/// already calls free, where no frontier takes the robot again. The 360°
/// LiDAR turns a trolley it sees into an object proposal, so the search
/// only has to bring the LiDAR within `range` and in line of sight of every
/// free place once. This is a greedy set cover (Chvátal 1979) over a lattice
/// of free places, with candidate viewpoints on the same lattice where the
/// robot has room to stand.

#include <cstdint>
#include <vector>

#include "common/geometry.h"
#include "common/occupancy_grid.h"
#include "common/work_meter.h"

namespace trolleybot::skills {

struct SearchViewpointOptions {
  double range = 6.0;      ///< [m] a place counts as seen from a viewpoint this near in line of sight
  double spacing = 1.0;    ///< [m] the lattice of places and candidates
  double clearance = 0.6;  ///< [m] a candidate has free cells all round to this distance
  double cover = 0.95;     ///< the share of the places the viewpoints must see (the cover stops there)
  /// [m²] with a `look_for` mask: a place is wanted when this much of the
  /// free floor about it is asked for. A trolley (0.6 x 0.7 m) that stands
  /// only on such floor puts at least a quarter of its 0.42 m² in one
  /// lattice square: 0.1 m² of it.
  double min_area = 0.1;
};

/// Viewpoints that together see at least `cover` of the free places of
/// `grid` inside `area` (empty: everywhere) and, when `look_for` is not
/// empty (one byte per cell of `grid`), those with min_area of free cells
/// marked 1 within the lattice's step about them, in the order the
/// greedy cover picked them (most newly seen first); std::invalid_argument
/// when `look_for` is of another size. Every free cell may be
/// a viewpoint. Unknown and occupied cells block the line of sight.
/// Deterministic: ties go to the lower cell index. `meter`, when given,
/// counts a unit per line of sight drawn (and an empty result when it is
/// cancelled).
std::vector<Vec2> searchViewpoints(const OccupancyGrid2D& grid, const Polygon2& area,
                                   const SearchViewpointOptions& options, WorkMeter* meter = nullptr,
                                   const std::vector<uint8_t>& look_for = {});

}  // namespace trolleybot::skills
