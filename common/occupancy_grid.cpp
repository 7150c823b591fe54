#include "common/occupancy_grid.h"

#include <algorithm>
#include <cmath>

namespace trolleybot {

bool OccupancyGrid2D::cellOf(const Vec2& p, int* ix, int* iy) const {
  if (!(resolution > 0.0) || !std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
  const double fx = std::floor((p.x() - origin.x()) / resolution), fy = std::floor((p.y() - origin.y()) / resolution);
  if (fx < 0 || fy < 0 || fx >= width || fy >= height) return false;
  *ix = static_cast<int>(fx);
  *iy = static_cast<int>(fy);
  return true;
}

Cell OccupancyGrid2D::at(const Vec2& p) const {
  int ix = 0, iy = 0;
  if (!cellOf(p, &ix, &iy)) return Cell::kUnknown;
  return cells[static_cast<size_t>(iy) * width + ix];
}

bool lineOfSight(const OccupancyGrid2D& grid, const Vec2& a, const Vec2& b) {
  if (!a.allFinite() || !b.allFinite() || !(grid.resolution > 0.0)) return false;
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * grid.resolution))));
  for (int i = 0; i <= n; ++i)
    if (grid.at(a + (b - a) * (static_cast<double>(i) / n)) == Cell::kOccupied) return false;
  return true;
}

int OccupancyGrid2D::count(Cell c) const { return static_cast<int>(std::count(cells.begin(), cells.end(), c)); }

double agreementOnKnown(const OccupancyGrid2D& a, const OccupancyGrid2D& b, int64_t* known_both) {
  int64_t both = 0, same = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const Cell ca = a.cells[static_cast<size_t>(y) * a.width + x], cb = b.at(a.center(x, y));
      if (ca == Cell::kUnknown || cb == Cell::kUnknown) continue;
      ++both;
      same += ca == cb;
    }
  if (known_both) *known_both = both;
  return both ? static_cast<double>(same) / static_cast<double>(both) : 0.0;
}

}  // namespace trolleybot
