#include "skills/planning/path_cost_oracle.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <set>

#include "common/errors.h"
#include "skills/planning/distance_field.h"

namespace trolleybot::skills {

const OptionTable<PathCostOptions>& pathCostOptionTable() {
  using O = PathCostOptions;
  static const auto t = OptionTable<O>()
                            .number("resolution", &O::resolution, 0.01, 5.0, "m", "of the oracle's grid")
                            .number("clearance_margin", &O::clearance_margin, 0.0, 2.0, "m", "as the planner's")
                            .number("snap_radius", &O::snap_radius, 0.0, 10.0, "m",
                                    "a target off the passable cells is moved to the nearest within this")
                            .flag("unknown_blocks", &O::unknown_blocks, "unknown cells block");
  return t;
}

bool PathCostOptions::isValid(std::string* why) const { return pathCostOptionTable().check(*this, why); }

PathCostOracle::PathCostOracle(const VehicleGeometry& vehicle, const PathCostOptions& options)
    : vehicle_(vehicle), options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("PathCostOptions", why);
}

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
  // A cell is passable when the axle fits somewhere in it: its centre or
  // one of eight points a third of a cell off it. By the centre alone, a door
  // only a little wider than the robot's need is open or shut by where the
  // 0.2 m grid happens to fall (a robot that drove in through one could
  // find every way out shut and call the building explored).
  const double need = vehicle_.width / 2 + options_.clearance_margin;
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const Vec2 c = origin_ + Vec2((x + 0.5) * res, (y + 0.5) * res);
      bool fits = field.clearance(c) >= need;
      for (int k = 0; k < 9 && !fits; ++k)
        if (k != 4) fits = field.clearance(c + res / 3 * Vec2(k % 3 - 1, k / 3 - 1)) >= need;
      passable_[static_cast<size_t>(y) * width_ + x] = fits;
    }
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

const PathCostOracle::Row* PathCostOracle::cached(int source, const std::vector<int>& targets) const {
  auto it = rows_.find(source);
  if (it == rows_.end()) return nullptr;
  // A cached row serves when it is complete (every reachable cell settled:
  // infinity means unreachable) or already has every target asked now.
  const Row& r = it->second;
  bool all = true;
  for (int t : targets) all &= t < 0 || std::isfinite(r.dist[t]);
  return r.complete || all ? &r : nullptr;
}

PathCostOracle::Row PathCostOracle::computeRow(int source, const std::vector<int>& targets) const {
  const float inf = std::numeric_limits<float>::infinity();
  // Dial's algorithm (a bucket queue): the step lengths as whole
  // millimetres, so that every key is an integer and the queue a ring of
  // buckets one longest step long — O(1) per push and pop, and exact
  // integer comparisons (the result does not depend on float ties).
  constexpr int32_t kUnset = std::numeric_limits<int32_t>::max();
  std::vector<int32_t> dist_mm(passable_.size(), kUnset);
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
  int32_t step_mm[16];
  int32_t longest = 0;
  for (int k = 0; k < 16; ++k) {
    step_mm[k] = static_cast<int32_t>(std::lround(1000.0 * res * std::hypot(dx[k], dy[k])));
    longest = std::max(longest, step_mm[k]);
  }
  const size_t ring = static_cast<size_t>(longest) + 1;
  std::vector<std::vector<int>> buckets(ring);
  size_t queued = 0;
  dist_mm[source] = 0;
  buckets[0].push_back(source);
  ++queued;
  int64_t current = 0;
  while (queued > 0 && left > 0) {
    std::vector<int>& bucket = buckets[static_cast<size_t>(current % static_cast<int64_t>(ring))];
    if (bucket.empty()) {
      ++current;
      continue;
    }
    const int i = bucket.back();
    bucket.pop_back();
    --queued;
    if (settled[i] || dist_mm[i] != current) continue;  // a stale entry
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
      const int32_t nd = static_cast<int32_t>(current) + step_mm[k];
      if (nd < dist_mm[j]) {
        dist_mm[j] = nd;
        buckets[static_cast<size_t>(nd) % ring].push_back(j);
        ++queued;
      }
    }
  }
  std::vector<float> dist(passable_.size(), inf);
  for (size_t i = 0; i < dist.size(); ++i)
    if (settled[i]) dist[i] = static_cast<float>(dist_mm[i] * 1e-3);
  // Unsettled cells stay out of the row; the search ran out (complete)
  // when nothing was left queued.
  const bool complete = queued == 0;
  Row r;
  r.dist = std::move(dist);
  r.complete = complete;
  for (uint8_t v : settled) r.settled += v;
  return r;
}

std::vector<double> PathCostOracle::costMatrix(const std::vector<Vec2>& points, WorkMeter* meter) {
  const size_t n = points.size();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> costs(n * n, inf);
  std::vector<int> cells(n);
  for (size_t i = 0; i < n; ++i) cells[i] = cellOf(points[i]);
  // The grid graph is undirected: row i only has to reach the targets after
  // it, and the matrix is filled symmetrically.
  std::vector<std::vector<int>> later(n);
  std::vector<const Row*> rows(n, nullptr);
  std::vector<size_t> todo;
  std::set<int> queued_cells;  // two targets in one cell: one row (the first's targets include the later's)
  for (size_t i = 0; i + 1 < n; ++i) {
    if (cells[i] < 0) continue;
    later[i].assign(cells.begin() + static_cast<long>(i) + 1, cells.end());
    rows[i] = cached(cells[i], later[i]);
    if (!rows[i] && queued_cells.insert(cells[i]).second) todo.push_back(i);
  }
  // Row by row, start to finish (a selection runs on a worker already).
  std::vector<Row> fresh(todo.size());
  size_t done = 0;
  for (; done < todo.size(); ++done) {
    if (meter && meter->cancelled()) break;
    fresh[done] = computeRow(cells[todo[done]], later[todo[done]]);
    if (meter) meter->add(fresh[done].settled);
  }
  rows_computed_ += static_cast<int64_t>(done);
  for (size_t k = 0; k < done; ++k) {
    Row& slot = rows_[cells[todo[k]]];
    slot = std::move(fresh[k]);
  }
  // Cancelled: the rows not computed are not cached (nor read), the result is not used.
  if (done < todo.size()) return costs;
  // Pointers into the map after every insertion (std::map keeps them valid).
  for (size_t i = 0; i + 1 < n; ++i)
    if (cells[i] >= 0 && !rows[i]) rows[i] = &rows_.at(cells[i]);
  for (size_t i = 0; i < n; ++i) {
    costs[i * n + i] = 0.0;
    if (!rows[i]) continue;
    const std::vector<float>& d = rows[i]->dist;
    for (size_t j = i + 1; j < n; ++j)
      if (cells[j] >= 0 && std::isfinite(d[cells[j]])) costs[i * n + j] = costs[j * n + i] = d[cells[j]];
  }
  return costs;
}

std::vector<double> PathCostOracle::costsFrom(const Vec2& from, const std::vector<Vec2>& points, WorkMeter* meter) {
  std::vector<double> costs(points.size(), std::numeric_limits<double>::infinity());
  const int source = cellOf(from);
  if (source < 0) return costs;
  std::vector<int> cells(points.size());
  for (size_t i = 0; i < points.size(); ++i) cells[i] = cellOf(points[i]);
  const Row* row = cached(source, cells);
  if (!row) {
    if (meter && meter->cancelled()) return costs;
    Row fresh = computeRow(source, cells);
    if (meter) meter->add(fresh.settled);
    ++rows_computed_;
    rows_[source] = std::move(fresh);
    row = &rows_.at(source);
  }
  for (size_t i = 0; i < points.size(); ++i)
    if (cells[i] >= 0 && std::isfinite(row->dist[cells[i]])) costs[i] = row->dist[cells[i]];
  return costs;
}

}  // namespace trolleybot::skills
