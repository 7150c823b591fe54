// ScanMatcher::matchGlobally: branch and bound over the whole field
// (world_model/scan_matcher.h; Hess et al., ICRA 2016, Sec. V).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "world_model/scan_matcher.h"

namespace trolleybot::world_model {

namespace {

/// The likelihood field's maxima over windows of 2^k × 2^k cells
/// (level[k][y·w + x] = max of level 0 over [x, x + 2^k) × [y, y + 2^k),
/// cells off the field counting 0), k = 0 … levels − 1.
std::vector<std::vector<float>> maxPooled(const std::vector<float>& field, int w, int h, int levels) {
  std::vector<std::vector<float>> out{field};
  for (int k = 1; k < levels; ++k) {
    const std::vector<float>& below = out.back();
    const int half = 1 << (k - 1);
    auto at = [&](int x, int y) { return x < w && y < h ? below[static_cast<size_t>(y) * w + x] : 0.0f; };
    std::vector<float> level(field.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        level[static_cast<size_t>(y) * w + x] =
            std::max(std::max(at(x, y), at(x + half, y)), std::max(at(x, y + half), at(x + half, y + half)));
    out.push_back(std::move(level));
  }
  return out;
}

struct Node {
  int yaw;    ///< heading index
  int x, y;   ///< the sensor's cell, the node's lowest corner
  int level;  ///< covers 2^level × 2^level sensor cells
  float bound;
};

}  // namespace

GlobalScanMatch ScanMatcher::matchGlobally(const Scan& scan, double yaw_step, double separation) const {
  GlobalScanMatch g;
  if (!hasMap()) {
    g.why = "no map yet";
    return g;
  }
  const std::vector<Vec2> pts = wallPoints(scan);
  g.points = static_cast<int>(pts.size());
  if (pts.size() < 30) {
    g.why = "too few wall-height returns (" + std::to_string(pts.size()) + ")";
    return g;
  }
  if (!(yaw_step > 0.0)) {
    g.why = "the heading step must be positive";
    return g;
  }
  // The returns' cell offsets from the sensor's cell, per heading: a sensor
  // in cell c puts return i into cell c + offset_i (its centre rounded).
  const int headings = std::max(1, static_cast<int>(std::ceil(2.0 * M_PI / yaw_step)));
  const double step = 2.0 * M_PI / headings;
  const size_t n = pts.size();
  std::vector<int> dx(static_cast<size_t>(headings) * n), dy(dx.size());
  for (int a = 0; a < headings; ++a) {
    const double c = std::cos(a * step), s = std::sin(a * step);
    for (size_t i = 0; i < n; ++i) {
      const Vec2& q = pts[i];
      dx[a * n + i] = static_cast<int>(std::floor((c * q.x() - s * q.y()) / resolution_ + 0.5));
      dy[a * n + i] = static_cast<int>(std::floor((s * q.x() + c * q.y()) / resolution_ + 0.5));
    }
  }
  // Levels up to nodes about 3 m wide (2^5 cells of 0.1 m) or the field's size.
  int levels = 1;
  while (levels < 6 && (1 << levels) < std::max(width_, height_)) ++levels;
  const std::vector<std::vector<float>> pooled = maxPooled(field_, width_, height_, levels);
  auto bound = [&](const Node& nd) {
    const std::vector<float>& f = pooled[nd.level];
    double sum = 0.0;
    const int reach = 1 << nd.level;
    for (size_t i = 0; i < n; ++i) {
      // The return's window of cells [x, x + 2^level): where it starts left
      // of (or below) the field, the window at 0 covers what is left of it.
      int x = nd.x + dx[nd.yaw * n + i], y = nd.y + dy[nd.yaw * n + i];
      if (x <= -reach || y <= -reach || x >= width_ || y >= height_) continue;
      x = std::max(x, 0);
      y = std::max(y, 0);
      sum += f[static_cast<size_t>(y) * width_ + x];
    }
    g.evaluations += static_cast<int64_t>(n);
    return static_cast<float>(sum / static_cast<double>(n));
  };
  auto poseOf = [&](const Node& nd) {
    return Pose2{origin_.x() + (nd.x + 0.5) * resolution_, origin_.y() + (nd.y + 0.5) * resolution_,
                 wrapAngle(nd.yaw * step)};
  };
  const int top = levels - 1, side = 1 << top;
  // One depth-first branch and bound, best child first; `skip` excludes
  // leaves (the second search: those near the best).
  auto search = [&](auto&& skip, Node* best_node) {
    float best = 0.0f;
    std::vector<Node> stack;
    {
      std::vector<Node> roots;
      for (int a = 0; a < headings; ++a)
        for (int y = 0; y < height_; y += side)
          for (int x = 0; x < width_; x += side) {
            Node nd{a, x, y, top, 0.0f};
            nd.bound = bound(nd);
            roots.push_back(nd);
          }
      // The stack pops the highest bound first.
      std::sort(roots.begin(), roots.end(), [](const Node& p, const Node& q) { return p.bound < q.bound; });
      stack = std::move(roots);
    }
    while (!stack.empty()) {
      const Node nd = stack.back();
      stack.pop_back();
      if (nd.bound <= best) continue;
      if (nd.level == 0) {
        if (skip(nd)) continue;
        best = nd.bound;  // a leaf's bound is its score
        *best_node = nd;
        continue;
      }
      const int half = 1 << (nd.level - 1);
      Node kids[4];
      int k = 0;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          Node c{nd.yaw, nd.x + i * half, nd.y + j * half, nd.level - 1, 0.0f};
          if (c.x >= width_ || c.y >= height_) continue;
          c.bound = bound(c);
          if (c.bound > best) kids[k++] = c;
        }
      std::sort(kids, kids + k, [](const Node& p, const Node& q) { return p.bound < q.bound; });
      for (int i = 0; i < k; ++i) stack.push_back(kids[i]);
    }
    return best;
  };
  Node best_node{0, 0, 0, 0, 0.0f};
  g.score = search([](const Node&) { return false; }, &best_node);
  if (g.score <= 0.0) {
    g.why = "no pose puts a return near a wall";
    return g;
  }
  g.best = poseOf(best_node);
  const double sep_cells = separation / resolution_;
  Node second{0, 0, 0, 0, 0.0f};
  g.runner_up_score =
      search([&](const Node& nd) { return std::hypot(nd.x - best_node.x, nd.y - best_node.y) < sep_cells; }, &second);
  g.runner_up = g.runner_up_score > 0.0 ? poseOf(second) : g.best;
  g.ok = true;
  return g;
}

}  // namespace trolleybot::world_model
