#include "hw/sim/floor_grid.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "common/errors.h"
#include "hw/sim/trolley_model.h"

namespace trolleybot::hw::sim {

FloorGrid::FloorGrid(const World& world, double resolution, bool with_trolleys)
    : res_(resolution), origin_(world.bounds_min) {
  const Vec2 ext = world.bounds_max - world.bounds_min;
  // A raster of more than kMaxCells (100 MB) is a world too large for the
  // resolution asked, not something to allocate.
  constexpr double kMaxCells = 1e8;
  const double cells = std::ceil(ext.x() / res_) * std::ceil(ext.y() / res_);
  if (!(res_ > 0.0) || !std::isfinite(cells) || cells > kMaxCells)
    throw InputError(world.source.empty() ? "world" : world.source,
                     "a floor raster of " + std::to_string(ext.x()) + " m x " + std::to_string(ext.y()) + " m at " +
                         std::to_string(res_) +
                         " m would have more than 1e8 cells; the world is too large for "
                         "this resolution (e.g. sim.coverage_resolution)");
  nx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / res_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(ext.y() / res_)));
  free_.assign(static_cast<size_t>(nx_) * ny_, 1);
  for (const auto& s : world.solids) {
    if (s.touchesFloor()) occupy(s.footprint());
  }
  if (with_trolleys) {
    for (const auto& t : world.trolleys) occupy(TrolleyModel::footprint(t.pose));
  }
}

void FloorGrid::occupy(const Polygon2& fp) {
  Vec2 lo = fp[0], hi = fp[0];
  for (const auto& v : fp) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin_.x()) / res_)));
  const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((hi.x() - origin_.x()) / res_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin_.y()) / res_)));
  const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((hi.y() - origin_.y()) / res_)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Vec2 c = origin_ + Vec2((x + 0.5) * res_, (y + 0.5) * res_);
      // A centre on the outline counts as inside: two boxes that share an
      // edge (an imported plan's rectangles, built from centre and size)
      // can both miss a centre on it by rounding, and a row of such cells
      // is a leak through a wall.
      if (pointInPolygon(fp, c) || distanceToPolygonBoundary(fp, c) < 1e-6) free_[static_cast<size_t>(y) * nx_ + x] = 0;
    }
}

int FloorGrid::cellIndex(const Vec2& p) const {
  const int x = static_cast<int>(std::floor((p.x() - origin_.x()) / res_));
  const int y = static_cast<int>(std::floor((p.y() - origin_.y()) / res_));
  if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return -1;
  return y * nx_ + x;
}

Vec2 FloorGrid::cellCenter(int index) const {
  return origin_ + Vec2((index % nx_ + 0.5) * res_, (index / nx_ + 0.5) * res_);
}

double FloorGrid::freeArea() const {
  return static_cast<double>(std::count(free_.begin(), free_.end(), 1)) * res_ * res_;
}

namespace {

/// Connected components of the set cells of `mask` (labels, -1 where unset,
/// numbered in raster order of their first cell) and their sizes.
std::vector<int> labelComponents(const std::vector<uint8_t>& mask, int nx, int ny, bool eight_connected,
                                 std::vector<int>* sizes) {
  std::vector<int> label(mask.size(), -1);
  sizes->clear();
  std::vector<int> stack;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i] || label[i] >= 0) continue;
    const int id = static_cast<int>(sizes->size());
    int count = 0;
    stack.push_back(static_cast<int>(i));
    label[i] = id;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      ++count;
      const int x = c % nx, y = c / nx;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || (!eight_connected && dx != 0 && dy != 0)) continue;
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
          const int j = yy * nx + xx;
          if (mask[j] && label[j] < 0) {
            label[j] = id;
            stack.push_back(j);
          }
        }
    }
    sizes->push_back(count);
  }
  return label;
}

}  // namespace

std::vector<int> FloorGrid::components(std::vector<int>* sizes) const {
  return labelComponents(free_, nx_, ny_, false, sizes);
}

std::vector<uint8_t> FloorGrid::componentOf(const Vec2& p) const { return floodFill(free_, p, false); }

std::vector<uint8_t> FloorGrid::clearanceMask(double clearance) const {
  std::vector<uint8_t> out = free_;
  const int r = static_cast<int>(std::ceil(clearance / res_));
  std::vector<std::pair<int, int>> disc;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (std::hypot(dx, dy) * res_ < clearance) disc.push_back({dx, dy});
  for (int y = 0; y < ny_; ++y)
    for (int x = 0; x < nx_; ++x) {
      if (free_[static_cast<size_t>(y) * nx_ + x]) continue;
      // Only occupied cells on the boundary of an obstacle can be the nearest one.
      bool boundary = false;
      const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
      for (const auto& n : nb)
        if (n[0] >= 0 && n[1] >= 0 && n[0] < nx_ && n[1] < ny_ && free_[n[1] * nx_ + n[0]]) boundary = true;
      if (!boundary) continue;
      for (const auto& [dx, dy] : disc) {
        const int xx = x + dx, yy = y + dy;
        if (xx >= 0 && yy >= 0 && xx < nx_ && yy < ny_) out[static_cast<size_t>(yy) * nx_ + xx] = 0;
      }
    }
  // The grid's border counts as a wall.
  for (int y = 0; y < ny_; ++y)
    for (int x = 0; x < nx_; ++x)
      if (std::min({x, y, nx_ - 1 - x, ny_ - 1 - y}) * res_ + 0.5 * res_ < clearance)
        out[static_cast<size_t>(y) * nx_ + x] = 0;
  return out;
}

std::vector<uint8_t> FloorGrid::floodFill(const std::vector<uint8_t>& mask, const Vec2& p, bool eight_connected) const {
  std::vector<uint8_t> out(mask.size(), 0);
  const int start = cellIndex(p);
  if (start < 0 || !mask[start]) return out;
  std::vector<int> stack{start};
  out[start] = 1;
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const int x = c % nx_, y = c / nx_;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!eight_connected && dx != 0 && dy != 0) continue;
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= nx_ || yy >= ny_) continue;
        const int j = yy * nx_ + xx;
        if (mask[j] && !out[j]) {
          out[j] = 1;
          stack.push_back(j);
        }
      }
  }
  return out;
}

std::vector<uint8_t> FloorGrid::largestComponent(const std::vector<uint8_t>& mask) const {
  std::vector<int> sizes;
  const std::vector<int> label = labelComponents(mask, nx_, ny_, true, &sizes);
  std::vector<uint8_t> out(mask.size(), 0);
  if (sizes.empty()) return out;
  const int best = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (size_t i = 0; i < mask.size(); ++i) out[i] = label[i] == best;
  return out;
}

OccupancyGrid2D blockingGrid(const World& world, const BaseOptions& base, double resolution, bool with_trolleys) {
  FloorGrid floor(world, resolution, with_trolleys);
  for (const auto& s : world.solids)
    if (!s.touchesFloor() && s.z_min < base.body_height) floor.occupy(s.footprint());
  OccupancyGrid2D g;
  g.origin = floor.origin();
  g.resolution = floor.resolution();
  g.width = floor.nx();
  g.height = floor.ny();
  g.cells.resize(floor.size());
  for (size_t i = 0; i < floor.size(); ++i) g.cells[i] = floor.freeMask()[i] ? Cell::kFree : Cell::kOccupied;
  return g;
}

std::vector<Polygon2> blockingPolygons(const World& world, const BaseOptions& base, bool with_trolleys) {
  std::vector<Polygon2> out;
  for (const auto& s : world.solids) {
    if (s.z_min >= base.body_height || s.z_max <= 0.02 || s.trolley >= 0) continue;
    out.push_back(s.footprint());
  }
  if (with_trolleys)
    for (const auto& t : world.trolleys) out.push_back(TrolleyModel::footprint(t.pose));
  return out;
}

}  // namespace trolleybot::hw::sim
