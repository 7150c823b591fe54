#pragma once
// Analytic occupancy grids for the planning tests.

#include <cmath>
#include <utility>
#include <vector>

#include "common/occupancy_grid.h"

namespace trolleybot::skills::testing {

/// A free `w` x `h` m grid at `res` with the listed rectangles (lower-left,
/// upper-right) occupied.
inline OccupancyGrid2D scene(double w, double h, double res, const std::vector<std::pair<Vec2, Vec2>>& occupied) {
  OccupancyGrid2D g;
  g.resolution = res;
  g.width = static_cast<int>(std::round(w / res));
  g.height = static_cast<int>(std::round(h / res));
  g.cells.assign(static_cast<size_t>(g.width) * g.height, Cell::kFree);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const Vec2 c = g.center(x, y);
      for (const auto& [lo, hi] : occupied)
        if (c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y())
          g.cells[static_cast<size_t>(y) * g.width + x] = Cell::kOccupied;
    }
  return g;
}

}  // namespace trolleybot::skills::testing
