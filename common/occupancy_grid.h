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

/// The smallest box of cells [x0, x1] x [y0, y1] whose state `pick(Cell)`
/// accepts; false (and the outputs untouched) when there is none. The
/// layout's passes work on such boxes: a growing map is mostly unknown margin.
template <typename Pick>
bool cellBox(const OccupancyGrid2D& g, Pick pick, int* x0, int* y0, int* x1, int* y1) {
  int bx0 = g.width, by0 = g.height, bx1 = -1, by1 = -1;
  for (int y = 0; y < g.height; ++y) {
    const Cell* row = g.cells.data() + static_cast<size_t>(y) * g.width;
    for (int x = 0; x < g.width; ++x)
      if (pick(row[x])) {
        bx0 = x < bx0 ? x : bx0;
        bx1 = x > bx1 ? x : bx1;
        by0 = y < by0 ? y : by0;
        by1 = y;
      }
  }
  if (bx1 < 0) return false;
  *x0 = bx0;
  *y0 = by0;
  *x1 = bx1;
  *y1 = by1;
  return true;
}

/// No occupied cell on the segment a–b (sampled every half cell; unknown
/// cells and the outside do not block).
bool lineOfSight(const OccupancyGrid2D& grid, const Vec2& a, const Vec2& b);

/// How far two grids (any origins and sizes) agree: over the cells of `a`
/// that both call known (`b` looked up at each cell's centre), the fraction
/// with the same state; *known_both gets their number. 0 when there are none.
double agreementOnKnown(const OccupancyGrid2D& a, const OccupancyGrid2D& b, int64_t* known_both = nullptr);

}  // namespace trolleybot
