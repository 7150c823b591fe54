#include "skills/planning/path_cost_oracle.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "skills/planning/distance_field.h"

namespace trolleybot::skills {

PathCostOracle::PathCostOracle(const VehicleGeometry& vehicle, const PathCostOptions& options)
    : vehicle_(vehicle), options_(options) {}

void PathCostOracle::setGrid(const OccupancyGrid2D& grid) {
  rows_.clear();
  rows_computed_ = 0;
  origin_ = grid.origin;
  const double res = options_.resolution;
  width_ = std::max(1, static_cast<int>(std::ceil(grid.width * grid.resolution / res)));
  height_ = std::max(1, static_cast<int>(std::ceil(grid.height * grid.resolution / res)));
  passable_.assign(static_cast<size_t>(width_) * height_, 0);
  if (grid.width <= 0 || grid.height <= 0) return;
  const DistanceField field(grid, options_.unknown_blocks);
  const double need = vehicle_.width / 2 + options_.clearance_margin;
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x)
      passable_[static_cast<size_t>(y) * width_ + x] =
          field.clearance(origin_ + Vec2((x + 0.5) * res, (y + 0.5) * res)) >= need;
}

int PathCostOracle::cellOf(const Vec2& p) const {
  if (width_ == 0 || !std::isfinite(p.x()) || !std::isfinite(p.y())) return -1;
  const double res = options_.resolution;
  const int cx = static_cast<int>(std::floor((p.x() - origin_.x()) / res));
  const int cy = static_cast<int>(std::floor((p.y() - origin_.y()) / res));
  const int r = static_cast<int>(std::ceil(options_.snap_radius / res));
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int y = std::max(0, cy - r); y <= std::min(height_ - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(width_ - 1, cx + r); ++x) {
      if (!passable_[static_cast<size_t>(y) * width_ + x]) continue;
      const double d = std::hypot(x - cx, y - cy);
      if (d < best_d && d * res <= options_.snap_radius + res) {
        best_d = d;
        best = y * width_ + x;
      }
    }
  return best;
}

const std::vector<float>& PathCostOracle::row(int source, const std::vector<int>& targets) {
  auto it = rows_.find(source);
  if (it != rows_.end()) {
    // Reuse a cached row when it is complete (every reachable cell settled:
    // infinity means unreachable) or already has every target asked now.
    const Row& r = it->second;
    bool all = true;
    for (int t : targets) all &= t < 0 || std::isfinite(r.dist[t]);
    if (r.complete || all) return r.dist;
  }
  ++rows_computed_;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> dist(passable_.size(), inf);
  std::vector<uint8_t> settled(passable_.size(), 0);
  std::vector<uint8_t> wanted(passable_.size(), 0);
  int left = 0;
  for (int t : targets)
    if (t >= 0 && !wanted[t]) {
      wanted[t] = 1;
      ++left;
    }
  // 16-connected: the 8 neighbours and the 8 knight moves (a knight move
  // needs both cells it passes between to be passable).
  static const int dx[16] = {1, -1, 0, 0, 1, 1, -1, -1, 2, 2, -2, -2, 1, 1, -1, -1};
  static const int dy[16] = {0, 0, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 2, -2, 2, -2};
  const double res = options_.resolution;
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[source] = 0.0f;
  q.push({0.0f, source});
  while (!q.empty() && left > 0) {
    const auto [d, i] = q.top();
    q.pop();
    if (settled[i]) continue;
    settled[i] = 1;
    if (wanted[i]) --left;
    const int x = i % width_, y = i / width_;
    for (int k = 0; k < 16; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) continue;
      const int j = ny * width_ + nx;
      if (!passable_[j] || settled[j]) continue;
      if (k >= 8) {
        // The two cells a knight move passes between: one step along its
        // long axis, with and without the short one.
        const bool long_x = std::abs(dx[k]) == 2;
        const int sx = long_x ? dx[k] / 2 : 0, sy = long_x ? 0 : dy[k] / 2;
        const int ax = x + sx, ay = y + sy, bx = x + sx + (long_x ? 0 : dx[k]), by = y + sy + (long_x ? dy[k] : 0);
        if (!passable_[static_cast<size_t>(ay) * width_ + ax] || !passable_[static_cast<size_t>(by) * width_ + bx])
          continue;
      }
      const float nd = d + static_cast<float>(res * std::hypot(dx[k], dy[k]));
      if (nd < dist[j]) {
        dist[j] = nd;
        q.push({nd, j});
      }
    }
  }
  // Unsettled cells keep their tentative distances out of the row.
  const bool complete = q.empty();
  for (size_t i = 0; i < dist.size(); ++i)
    if (!settled[i]) dist[i] = inf;
  Row& r = rows_[source];
  r.dist = std::move(dist);
  r.complete = complete;
  return r.dist;
}

std::vector<double> PathCostOracle::costMatrix(const std::vector<Vec2>& points) {
  const size_t n = points.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> costs(n * n, inf);
  std::vector<int> cells(n);
  for (size_t i = 0; i < n; ++i) cells[i] = cellOf(points[i]);
  // The grid graph is undirected: row i only has to reach the targets after
  // it, and the matrix is filled symmetrically.
  for (size_t i = 0; i < n; ++i) {
    costs[i * n + i] = 0.0;
    if (cells[i] < 0 || i + 1 == n) continue;
    const std::vector<int> later(cells.begin() + static_cast<long>(i) + 1, cells.end());
    const std::vector<float>& d = row(cells[i], later);
    for (size_t j = i + 1; j < n; ++j)
      if (cells[j] >= 0 && std::isfinite(d[cells[j]])) costs[i * n + j] = costs[j * n + i] = d[cells[j]];
  }
  return costs;
}

}  // namespace trolleybot::skills
