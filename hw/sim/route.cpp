#include "hw/sim/route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <queue>

namespace trolleybot::hw::sim {

GroundTruthRouter::GroundTruthRouter(const World& world, double clearance, double resolution)
    : grid_(world, resolution, /*with_trolleys=*/true), cspace_(grid_.clearanceMask(clearance)) {
  // Distance to the nearest occupied cell, for paths that keep to the middle
  // of corridors and rooms instead of hugging walls.
  cv::Mat free(grid_.ny(), grid_.nx(), CV_8UC1);
  for (int y = 0; y < grid_.ny(); ++y)
    for (int x = 0; x < grid_.nx(); ++x)
      free.at<uint8_t>(y, x) = grid_.freeMask()[static_cast<size_t>(y) * grid_.nx() + x] ? 255 : 0;
  cv::Mat dist;
  cv::distanceTransform(free, dist, cv::DIST_L2, 3);
  clearance_.resize(cspace_.size());
  for (int y = 0; y < grid_.ny(); ++y)
    for (int x = 0; x < grid_.nx(); ++x)
      clearance_[static_cast<size_t>(y) * grid_.nx() + x] = dist.at<float>(y, x) * static_cast<float>(resolution);
}

bool GroundTruthRouter::reachable(const Vec2& p) const {
  const int c = grid_.cellIndex(p);
  return c >= 0 && cspace_[c];
}

std::vector<Vec2> GroundTruthRouter::reachableCells(const Vec2& from) const {
  const auto mask = grid_.floodFill(cspace_, from);
  std::vector<Vec2> out;
  for (size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) out.push_back(grid_.cellCenter(static_cast<int>(i)));
  return out;
}

bool GroundTruthRouter::lineFree(const Vec2& a, const Vec2& b) const {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * grid_.resolution()))));
  for (int k = 0; k <= n; ++k)
    if (!reachable(a + (b - a) * (static_cast<double>(k) / n))) return false;
  return true;
}

std::vector<Vec2> GroundTruthRouter::path(const Vec2& from, const Vec2& to) const {
  const int s = grid_.cellIndex(from), g = grid_.cellIndex(to);
  if (s < 0 || g < 0 || !cspace_[s] || !cspace_[g]) return {};
  const int nx = grid_.nx(), ny = grid_.ny();
  std::vector<double> cost(cspace_.size(), std::numeric_limits<double>::infinity());
  std::vector<int> parent(cspace_.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto h = [&](int c) { return (grid_.cellCenter(c) - grid_.cellCenter(g)).norm(); };
  cost[s] = 0.0;
  open.push({h(s), s});
  while (!open.empty()) {
    const auto [f, c] = open.top();
    open.pop();
    if (c == g) break;
    if (f - h(c) > cost[c] + 1e-9) continue;
    const int x = c % nx, y = c / nx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
        const int n = yy * nx + xx;
        if (!cspace_[n]) continue;
        // Cells closer than kPreferred to an obstacle cost up to 1 + kWeight times more.
        constexpr double kPreferred = 1.2, kWeight = 4.0;
        const double near = std::max(0.0, (kPreferred - clearance_[n]) / kPreferred);
        const double nc = cost[c] + grid_.resolution() * std::hypot(dx, dy) * (1.0 + kWeight * near);
        if (nc < cost[n]) {
          cost[n] = nc;
          parent[n] = c;
          open.push({nc + h(n), n});
        }
      }
  }
  if (parent[g] < 0 && g != s) return {};
  std::vector<Vec2> raw;
  for (int c = g; c >= 0; c = parent[c]) raw.push_back(grid_.cellCenter(c));
  std::reverse(raw.begin(), raw.end());
  raw.front() = from;
  raw.back() = to;
  // Shortcut by line of sight only where it keeps the clearance the cost
  // asked for, then resample so that followers see corners coming.
  std::vector<Vec2> sparse{raw.front()};
  size_t i = 0;
  while (i + 1 < raw.size()) {
    size_t j = std::min(raw.size() - 1, i + 20);
    while (j > i + 1 && !lineFree(raw[i], raw[j])) --j;
    sparse.push_back(raw[j]);
    i = j;
  }
  std::vector<Vec2> out{sparse.front()};
  for (size_t k = 1; k < sparse.size(); ++k) {
    const Vec2 a = sparse[k - 1], b = sparse[k];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.25)));
    for (int m = 1; m <= n; ++m) out.push_back(a + (b - a) * (static_cast<double>(m) / n));
  }
  return out;
}

}  // namespace trolleybot::hw::sim
