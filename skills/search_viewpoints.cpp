#include "skills/search_viewpoints.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolleybot::skills {

namespace {

/// Whether the straight line between two cells crosses only free cells
/// (Bresenham's line; both ends included).
bool lineOfSight(const OccupancyGrid2D& g, int x0, int y0, int x1, int y1) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    if (g.cells[static_cast<size_t>(y0) * g.width + x0] != Cell::kFree) return false;
    if (x0 == x1 && y0 == y1) return true;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

}  // namespace

std::vector<Vec2> searchViewpoints(const OccupancyGrid2D& g, const Polygon2& area, const SearchViewpointOptions& o,
                                   WorkMeter* meter, const std::vector<uint8_t>& look_for) {
  std::vector<Vec2> chosen;
  if (g.width <= 0 || g.height <= 0 || g.resolution <= 0.0) return chosen;
  if (!look_for.empty() && look_for.size() != g.cells.size())
    throw std::invalid_argument("searchViewpoints: look_for has " + std::to_string(look_for.size()) +
                                " cells, the grid " + std::to_string(g.cells.size()));
  const int step = std::max(1, static_cast<int>(std::lround(o.spacing / g.resolution)));
  const int clear = static_cast<int>(std::ceil(o.clearance / g.resolution));
  const auto freeAt = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < g.width && y < g.height &&
           g.cells[static_cast<size_t>(y) * g.width + x] == Cell::kFree;
  };
  struct Place {
    int x, y;
  };
  // A lattice point stands for the step x step cells about it: wanted when
  // min_area of free ones are asked for (a strip along a wall, a corner
  // behind a cabinet, narrower than the lattice; not a stray cell).
  const int min_cells = std::max(1, static_cast<int>(std::ceil(o.min_area / (g.resolution * g.resolution))));
  const auto wanted = [&](int x, int y) {
    if (look_for.empty()) return true;
    int n = 0;
    for (int cy = std::max(0, y - step / 2); cy < std::min(g.height, y - step / 2 + step); ++cy)
      for (int cx = std::max(0, x - step / 2); cx < std::min(g.width, x - step / 2 + step); ++cx) {
        const size_t i = static_cast<size_t>(cy) * g.width + cx;
        n += look_for[i] && g.cells[i] == Cell::kFree;
      }
    return n >= min_cells;
  };
  // The places on a lattice of `step` cells; index[j * nx + i] is the
  // place at lattice point (i, j), or -1.
  const int nx = (g.width - step / 2 + step - 1) / step, ny = (g.height - step / 2 + step - 1) / step;
  std::vector<int> index(static_cast<size_t>(nx) * ny, -1);
  std::vector<Place> places, candidates;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int x = step / 2 + i * step, y = step / 2 + j * step;
      if (!freeAt(x, y) || (!area.empty() && !pointInPolygon(area, g.center(x, y)))) continue;
      if (wanted(x, y)) {
        index[static_cast<size_t>(j) * nx + i] = static_cast<int>(places.size());
        places.push_back({x, y});
      }
      bool room = true;
      for (int dy = -clear; dy <= clear && room; ++dy)
        for (int dx = -clear; dx <= clear && room; ++dx)
          if (dx * dx + dy * dy <= clear * clear) room = freeAt(x + dx, y + dy);
      if (room) candidates.push_back({x, y});
    }
  if (places.empty() || candidates.empty()) return chosen;
  // What each candidate sees: the places within range on the lattice around it.
  const int reach = static_cast<int>(std::floor(o.range / (step * g.resolution)));
  std::vector<std::vector<int>> sees(candidates.size());
  for (size_t c = 0; c < candidates.size(); ++c) {
    if (meter && meter->cancelled()) return {};
    const int ci = (candidates[c].x - step / 2) / step, cj = (candidates[c].y - step / 2) / step;
    for (int j = std::max(0, cj - reach); j <= std::min(ny - 1, cj + reach); ++j)
      for (int i = std::max(0, ci - reach); i <= std::min(nx - 1, ci + reach); ++i) {
        const int p = index[static_cast<size_t>(j) * nx + i];
        if (p < 0 || (i - ci) * (i - ci) + (j - cj) * (j - cj) > reach * reach) continue;
        if (meter) meter->add(1);
        if (lineOfSight(g, candidates[c].x, candidates[c].y, places[static_cast<size_t>(p)].x,
                        places[static_cast<size_t>(p)].y))
          sees[c].push_back(p);
      }
  }
  // Greedy cover: the candidate seeing the most places not yet seen.
  std::vector<char> seen(places.size(), 0);
  size_t covered = 0;
  const size_t want = static_cast<size_t>(std::ceil(o.cover * static_cast<double>(places.size())));
  std::vector<char> used(candidates.size(), 0);
  while (covered < want) {
    int best = -1, best_gain = 0;
    for (size_t c = 0; c < candidates.size(); ++c) {
      if (used[c]) continue;
      int gain = 0;
      for (int p : sees[c]) gain += !seen[static_cast<size_t>(p)];
      if (gain > best_gain) {
        best_gain = gain;
        best = static_cast<int>(c);
      }
    }
    if (best < 0) break;  // the rest is seen from no candidate
    used[static_cast<size_t>(best)] = 1;
    for (int p : sees[static_cast<size_t>(best)]) {
      covered += !seen[static_cast<size_t>(p)];
      seen[static_cast<size_t>(p)] = 1;
    }
    const Place& c = candidates[static_cast<size_t>(best)];
    chosen.push_back(g.center(c.x, c.y));
  }
  return chosen;
}

}  // namespace trolleybot::skills
