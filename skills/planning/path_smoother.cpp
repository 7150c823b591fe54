#include "skills/planning/path_smoother.h"

#include "skills/target_options.h"

#include <algorithm>
#include <cmath>

#include "common/errors.h"

namespace trolleybot::skills {

bool PathSmootherOptions::isValid(std::string* why) const {
  // The option table is the one range check (skills/target_options.cpp).
  return skillsSmootherOptionTable().check(*this, why);
}

namespace {

/// Menger curvature of three points: 4·area / (|ab|·|bc|·|ca|).
double menger(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double ab = (b - a).norm(), bc = (c - b).norm(), ca = (a - c).norm();
  const double denom = ab * bc * ca;
  if (denom < 1e-12) return 0.0;
  const Vec2 u = b - a, v = c - a;
  return 2.0 * std::abs(u.x() * v.y() - u.y() * v.x()) / denom;
}

/// Max curvature of positions x[a..b] at a spacing along the polyline.
double maxCurvature(const std::vector<Vec2>& x, double spacing) {
  const size_t n = x.size();
  std::vector<double> s(n, 0.0);
  for (size_t i = 1; i < n; ++i) s[i] = s[i - 1] + (x[i] - x[i - 1]).norm();
  double worst = 0.0;
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < n; ++i) {
    while (lo < i && s[i] - s[lo + 1] >= spacing) ++lo;
    while (hi < n && s[hi] - s[i] < spacing) ++hi;
    if (hi >= n || s[i] - s[lo] < spacing) continue;
    worst = std::max(worst, menger(x[lo], x[i], x[hi]));
  }
  return worst;
}

/// 0, then the last pose of each direction segment.
std::vector<size_t> segmentEnds(const std::vector<PathPose>& p) {
  std::vector<size_t> ends{0};
  for (size_t e : directionSegmentEnds(p)) ends.push_back(e);
  return ends;
}

}  // namespace

double maxPathCurvature(const std::vector<PathPose>& path, double spacing) {
  if (path.size() < 3) return 0.0;
  const std::vector<size_t> ends = segmentEnds(path);
  double worst = 0.0;
  for (size_t k = 0; k + 1 < ends.size(); ++k) {
    std::vector<Vec2> x;
    for (size_t i = ends[k]; i <= ends[k + 1]; ++i) x.push_back(path[i].pose.position());
    worst = std::max(worst, maxCurvature(x, spacing));
  }
  return worst;
}

int smoothPath(std::vector<PathPose>* path, const std::function<double(const Pose2&)>& clearance, double margin,
               double max_curvature, const PathSmootherOptions& o) {
  std::string why;
  if (!o.isValid(&why)) throw InputError("path smoother options", why);
  std::vector<PathPose>& p = *path;
  if (p.size() < 7 || o.iterations == 0) return 0;
  const std::vector<size_t> ends = segmentEnds(p);
  const double want = margin + o.push_clearance;
  int changed = 0;
  for (size_t k = 0; k + 1 < ends.size(); ++k) {
    const size_t a = ends[k], b = ends[k + 1];
    if (b < a + 6) continue;
    const bool reverse = p[a + 1].reverse;
    std::vector<Vec2> x;
    for (size_t i = a; i <= b; ++i) x.push_back(p[i].pose.position());
    const size_t n = x.size();
    const double bound = std::max(maxCurvature(x, 0.3), o.curvature_slack * max_curvature);
    // The heading at interior point i: along the chord of its neighbours
    // (the vehicle faces backwards on a reverse segment).
    auto yawAt = [&](const std::vector<Vec2>& xs, size_t i) {
      const Vec2 t = xs[i + 1] - xs[i - 1];
      const double yaw = std::atan2(t.y(), t.x());
      return reverse ? std::remainder(yaw + M_PI, 2 * M_PI) : yaw;
    };
    bool any = false;
    for (int it = 0; it < o.iterations; ++it) {
      std::vector<Vec2> next = x;
      for (size_t i = 2; i + 2 < n; ++i) {
        // The pull may not tighten a bend beyond the planning limit: a
        // point's move is kept only if its own curvature (against the points
        // three away) stays below the larger of the limit and its curvature
        // before — a wiggle flattens, a full-lock arc does not shrink (the
        // pull alone, a curve-shortening flow, would tighten every arc).
        const size_t lo = i >= 3 ? i - 3 : 0, hi = std::min(n - 1, i + 3);
        Vec2 step = o.smooth_weight * (x[i - 1] + x[i + 1] - 2.0 * x[i]);
        if (menger(x[lo], x[i] + step, x[hi]) > std::max(max_curvature, menger(x[lo], x[i], x[hi])))
          step = Vec2::Zero();
        const double yaw = yawAt(x, i);
        const double c = clearance({x[i].x(), x[i].y(), yaw});
        if (c < want && o.obstacle_weight > 0) {
          const double h = 0.02;
          const double gx = clearance({x[i].x() + h, x[i].y(), yaw}) - clearance({x[i].x() - h, x[i].y(), yaw});
          const double gy = clearance({x[i].x(), x[i].y() + h, yaw}) - clearance({x[i].x(), x[i].y() - h, yaw});
          step += o.obstacle_weight * (want - c) * Vec2(gx, gy) / (2 * h);
        }
        // A small fraction of the spacing per iteration: neighbours move
        // together and the polyline does not zig-zag.
        const double cap = 0.02 * std::min((x[i] - x[i - 1]).norm(), (x[i + 1] - x[i]).norm());
        if (step.norm() > cap) step *= cap / step.norm();
        next[i] = x[i] + step;
      }
      bool ok = maxCurvature(next, 0.3) <= bound;
      for (size_t i = 2; ok && i + 2 < n; ++i) ok = clearance({next[i].x(), next[i].y(), yawAt(next, i)}) >= margin;
      if (!ok) break;
      x.swap(next);
      any = true;
    }
    if (!any) continue;
    for (size_t i = 2; i + 2 < n; ++i) p[a + i].pose = {x[i].x(), x[i].y(), yawAt(x, i)};
    ++changed;
  }
  return changed;
}

}  // namespace trolleybot::skills
