#pragma once
/// A 2D occupancy grid (occupied / free / unknown) in the map frame: the
/// world model's M_o and the planners' input share this one type.

#include <cstdint>
#include <vector>

#include "common/geometry.h"

namespace trolleybot {

enum class Cell : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

/// Row-major from `origin` (cell (0, 0)'s lower-left corner), x along columns.
struct OccupancyGrid2D {
  Vec2 origin{0.0, 0.0};
  double resolution = 0.1;  ///< [m] cell size
  int width = 0, height = 0;
  std::vector<Cell> cells;

  Cell at(const Vec2& p) const;  ///< kUnknown outside
  Vec2 center(int ix, int iy) const { return origin + Vec2((ix + 0.5) * resolution, (iy + 0.5) * resolution); }
  /// The cell containing p; false when outside the grid.
  bool cellOf(const Vec2& p, int* ix, int* iy) const;
  int count(Cell c) const;
};

/// No occupied cell on the segment a–b (sampled every half cell; unknown
/// cells and the outside do not block).
bool lineOfSight(const OccupancyGrid2D& grid, const Vec2& a, const Vec2& b);

/// How far two grids (any origins and sizes) agree: over the cells of `a`
/// that both call known (`b` looked up at each cell's centre), the fraction
/// with the same state; *known_both gets their number. 0 when there are none.
double agreementOnKnown(const OccupancyGrid2D& a, const OccupancyGrid2D& b, int64_t* known_both = nullptr);

}  // namespace trolleybot
