#include "world_model/ndt_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trolleybot::world_model {

void NdtMap::insert(const std::vector<Vec2>& points) {
  const double r = options_.resolution;
  for (const Vec2& p : points) {
    if (!p.allFinite()) continue;
    const double fx = std::floor(p.x() / r), fy = std::floor(p.y() / r);
    if (std::abs(fx) > 1e9 || std::abs(fy) > 1e9) continue;
    Cell& c = cells_[key(static_cast<int>(fx), static_cast<int>(fy))];
    if (c.n >= options_.max_points) {
      // Old returns weigh half: the cell follows a wall that moved a little
      // (the map's own corrections), and its sums stay bounded.
      c.n *= 0.5;
      c.sx *= 0.5;
      c.sy *= 0.5;
      c.sxx *= 0.5;
      c.sxy *= 0.5;
      c.syy *= 0.5;
    }
    c.n += 1.0;
    c.sx += p.x();
    c.sy += p.y();
    c.sxx += p.x() * p.x();
    c.sxy += p.x() * p.y();
    c.syy += p.y() * p.y();
  }
}

bool NdtMap::gaussian(int ix, int iy, double min_sigma, Gaussian* g) const {
  const auto it = cells_.find(key(ix, iy));
  if (it == cells_.end() || it->second.n < options_.min_points) return false;
  const Cell& c = it->second;
  const double mx = c.sx / c.n, my = c.sy / c.n;
  double a = c.sxx / c.n - mx * mx, b = c.sxy / c.n - mx * my, d = c.syy / c.n - my * my;
  // The covariance's eigenvalues, each floored (a wall's returns lie on a
  // line: across it the spread is the range noise, never zero).
  const double tr = 0.5 * (a + d), det = a * d - b * b;
  const double disc = std::sqrt(std::max(0.0, tr * tr - det));
  const double floor2 = min_sigma * min_sigma;
  const double l1 = std::max(tr + disc, floor2), l2 = std::max(tr - disc, floor2);
  // Eigenvector of l1 (the line's direction).
  Vec2 v = std::abs(b) > 1e-12 ? Vec2(tr + disc - d, b) : (a >= d ? Vec2(1.0, 0.0) : Vec2(0.0, 1.0));
  v.normalize();
  if (!v.allFinite()) v = Vec2(1.0, 0.0);
  // Σ⁻¹ = v vᵀ / l1 + u uᵀ / l2, u ⟂ v.
  const Vec2 u(-v.y(), v.x());
  a = v.x() * v.x() / l1 + u.x() * u.x() / l2;
  b = v.x() * v.y() / l1 + u.x() * u.y() / l2;
  d = v.y() * v.y() / l1 + u.y() * u.y() / l2;
  *g = {Vec2(mx, my), a, b, d};
  return true;
}

double NdtMap::covered(const std::vector<Vec2>& points, const Pose2& pose, double radius) const {
  if (points.empty()) return 0.0;
  const double r = options_.resolution;
  const int k = static_cast<int>(std::ceil(radius / r));
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  int n = 0;
  for (const Vec2& q : points) {
    const double x = pose.x + c * q.x() - s * q.y(), y = pose.y + s * q.x() + c * q.y();
    const int ix = static_cast<int>(std::floor(x / r)), iy = static_cast<int>(std::floor(y / r));
    bool near = false;
    for (int dy = -k; dy <= k && !near; ++dy)
      for (int dx = -k; dx <= k && !near; ++dx) {
        const auto it = cells_.find(key(ix + dx, iy + dy));
        near = it != cells_.end() && it->second.n >= options_.min_points;
      }
    n += near;
  }
  return static_cast<double>(n) / points.size();
}

NdtFit NdtMap::fit(const std::vector<Vec2>& points, const Pose2& guess, bool wide) const {
  NdtFit fit;
  fit.pose = guess;
  fit.points = static_cast<int>(points.size());
  if (cells_.empty()) {
    fit.why = "no map yet";
    return fit;
  }
  if (points.size() < 30) {
    fit.why = "too few wall-height returns (" + std::to_string(points.size()) + ")";
    return fit;
  }
  const double r = options_.resolution, lever = options_.yaw_lever;
  const double in2 = options_.inlier_mahalanobis * options_.inlier_mahalanobis;
  Pose2 p = guess;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  bool solved = false;
  // The point's four nearest cells (by centre), each a Gaussian; calls f(g, d, m2).
  double sigma = options_.min_sigma;
  auto around = [&](double x, double y, auto&& f) {
    const int ix = static_cast<int>(std::floor(x / r - 0.5)), iy = static_cast<int>(std::floor(y / r - 0.5));
    Gaussian g;
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        if (gaussian(ix + dx, iy + dy, sigma, &g)) {
          const Vec2 d = Vec2(x, y) - g.mean;
          f(g, d, d.x() * (g.ixx * d.x() + g.ixy * d.y()) + d.y() * (g.ixy * d.x() + g.iyy * d.y()));
        }
  };
  // The share of the points within inlier_mahalanobis of a distribution at `at`.
  auto inlierShare = [&](const Pose2& at) {
    const double c = std::cos(at.yaw), s = std::sin(at.yaw);
    int n = 0;
    for (const Vec2& q : points) {
      double best = 1e9;
      around(at.x + c * q.x() - s * q.y(), at.y + s * q.x() + c * q.y(),
             [&](const Gaussian&, const Vec2&, double m2) { best = std::min(best, m2); });
      n += best <= in2;
    }
    return static_cast<double>(n) / points.size();
  };
  fit.guess_inliers = inlierShare(guess);
  const int iterations = std::max(1, options_.max_iterations);
  // Wide: the first half of the iterations on the wide distributions, the
  // rest on the narrow; otherwise the narrow only.
  for (int it = wide ? 0 : iterations; it < 2 * iterations; ++it) {
    if (it == 0) sigma = std::max(options_.coarse_sigma, options_.min_sigma);
    if (it == iterations) sigma = options_.min_sigma;
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
    for (const Vec2& q : points) {
      const double x = p.x + c * q.x() - s * q.y(), y = p.y + s * q.x() + c * q.y();
      // dp/d(x, y, L·yaw).
      Eigen::Matrix<double, 2, 3> jac;
      jac << 1.0, 0.0, (-s * q.x() - c * q.y()) / lever, 0.0, 1.0, (c * q.x() - s * q.y()) / lever;
      around(x, y, [&](const Gaussian& g, const Vec2& d, double m2) {
        // Iteratively reweighted: each distribution's Mahalanobis residual,
        // weighed by its NDT score exp(−m²/2) (a far point counts nothing).
        const double w = std::exp(-0.5 * m2);
        if (w < 1e-6) return;
        Eigen::Matrix2d info;
        info << g.ixx, g.ixy, g.ixy, g.iyy;
        h += w * jac.transpose() * info * jac;
        grad += w * jac.transpose() * (info * Eigen::Vector2d(d.x(), d.y()));
      });
    }
    es.compute(h);
    const double top = es.eigenvalues().maxCoeff();
    if (!(top > 0.0)) break;
    solved = true;
    fit.information = h;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const double lambda = es.eigenvalues()(k);
      if (lambda < options_.min_information * top) continue;
      const Eigen::Vector3d v = es.eigenvectors().col(k);
      step -= v * (v.dot(grad) / lambda);
    }
    // A step of more than a cell is not a local fit's: stop there.
    const double n = step.norm();
    if (n > r) step *= r / n;
    p = {p.x + step(0), p.y + step(1), wrapAngle(p.yaw + step(2) / lever)};
    if (n < 1e-4) {
      if (it >= iterations) break;
      it = iterations - 1;  // converged on the wide ones: on to the narrow
    }
  }
  if (!solved) {
    fit.why = "no return near the map's walls";
    return fit;
  }
  const double top = es.eigenvalues().maxCoeff();
  bool fixed[3] = {false, false, false};
  for (int k = 0; k < 3; ++k)
    if (es.eigenvalues()(k) >= options_.min_information * top) {
      const Eigen::Vector3d v = es.eigenvectors().col(k);
      for (int a = 0; a < 3; ++a) fixed[a] = fixed[a] || std::abs(v(a)) > 0.5;
    }
  fit.constrained_x = fixed[0];
  fit.constrained_y = fixed[1];
  fit.inliers = inlierShare(p);
  fit.pose = p;
  fit.ok = true;
  return fit;
}

void NdtMap::save(ArchiveWriter& w) const {
  w.section("ndt map");
  std::vector<uint64_t> keys;
  keys.reserve(cells_.size());
  for (const auto& [k, c] : cells_) keys.push_back(k);
  std::sort(keys.begin(), keys.end());  // the same bytes for the same map
  w.u64(keys.size());
  for (uint64_t k : keys) {
    const Cell& c = cells_.at(k);
    w.u64(k);
    for (double v : {c.n, c.sx, c.sy, c.sxx, c.sxy, c.syy}) w.f64(v);
  }
}

void NdtMap::load(ArchiveReader& r) {
  r.section("ndt map");
  cells_.clear();
  const uint64_t n = r.count("ndt cells", sizeof(uint64_t) + 6 * sizeof(double));
  for (uint64_t i = 0; i < n; ++i) {
    const uint64_t k = r.u64("ndt cell key");
    Cell c;
    for (double* v : {&c.n, &c.sx, &c.sy, &c.sxx, &c.sxy, &c.syy}) *v = r.finite("ndt cell sum");
    if (c.n < 0.0 || c.n > options_.max_points + 1.0) r.fail("an ndt cell's count is out of range");
    cells_[k] = c;
  }
}

}  // namespace trolleybot::world_model
