#include "world_model/scan_matcher.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::world_model {

void ScanMatcher::setMap(const OccupancyGrid2D& walls) { buildField(walls, 0, 0, walls.width, walls.height); }

void ScanMatcher::setMap(const OccupancyGrid2D& walls, const Vec2& centre, double radius) {
  const double r = std::max(0.0, radius) / walls.resolution;
  const double cx = (centre.x() - walls.origin.x()) / walls.resolution,
               cy = (centre.y() - walls.origin.y()) / walls.resolution;
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    buildField(walls, 0, 0, 0, 0);
    return;
  }
  const int x0 = std::clamp(static_cast<int>(std::floor(cx - r)), 0, walls.width);
  const int y0 = std::clamp(static_cast<int>(std::floor(cy - r)), 0, walls.height);
  const int x1 = std::clamp(static_cast<int>(std::ceil(cx + r)), 0, walls.width);
  const int y1 = std::clamp(static_cast<int>(std::ceil(cy + r)), 0, walls.height);
  buildField(walls, x0, y0, x1 - x0, y1 - y0);
}

void ScanMatcher::buildField(const OccupancyGrid2D& walls, int x0, int y0, int w, int h) {
  origin_ = walls.origin + Vec2(x0, y0) * walls.resolution;
  resolution_ = walls.resolution;
  width_ = w;
  height_ = h;
  const size_t n = static_cast<size_t>(width_) * height_;
  // Distance to the nearest wall cell: two chamfer passes (3-4 weights, in thirds of a cell).
  constexpr float kFar = 1e6f;
  std::vector<float> d(n, kFar);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x)
      if (walls.cells[static_cast<size_t>(y + y0) * walls.width + (x + x0)] == Cell::kOccupied)
        d[static_cast<size_t>(y) * width_ + x] = 0.0f;
  auto relax = [&](int x, int y, int dx, int dy, float weight) {
    const int nx = x + dx, ny = y + dy;
    if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_) return;
    float& here = d[static_cast<size_t>(y) * width_ + x];
    here = std::min(here, d[static_cast<size_t>(ny) * width_ + nx] + weight);
  };
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      relax(x, y, -1, 0, 3.0f);
      relax(x, y, 0, -1, 3.0f);
      relax(x, y, -1, -1, 4.0f);
      relax(x, y, 1, -1, 4.0f);
    }
  for (int y = height_ - 1; y >= 0; --y)
    for (int x = width_ - 1; x >= 0; --x) {
      relax(x, y, 1, 0, 3.0f);
      relax(x, y, 0, 1, 3.0f);
      relax(x, y, 1, 1, 4.0f);
      relax(x, y, -1, 1, 4.0f);
    }
  dist_.resize(n);
  field_.resize(n);
  const double s = options_.sigma / resolution_;  // in cells
  for (size_t i = 0; i < n; ++i) {
    dist_[i] = d[i] / 3.0f;
    field_[i] = static_cast<float>(std::exp(-0.5 * dist_[i] * dist_[i] / (s * s)));
  }
}

double ScanMatcher::scoreAt(const std::vector<Vec2>& pts, const Pose2& p, int* inliers) const {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  double sum = 0.0;
  int in = 0;
  for (const Vec2& q : pts) {
    const double x = p.x + c * q.x() - s * q.y(), y = p.y + s * q.x() + c * q.y();
    // Bilinear between the four cell centres around the point: the score
    // varies within a cell, so that the best pose is not wherever a cell's
    // flat top first ties.
    const double gx = (x - origin_.x()) / resolution_ - 0.5, gy = (y - origin_.y()) / resolution_ - 0.5;
    const int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
    if (ix < 0 || iy < 0 || ix + 1 >= width_ || iy + 1 >= height_) continue;
    const double fx = gx - ix, fy = gy - iy;
    const size_t i = static_cast<size_t>(iy) * width_ + ix;
    const size_t j = i + static_cast<size_t>(width_);
    sum += (1 - fy) * ((1 - fx) * field_[i] + fx * field_[i + 1]) + fy * ((1 - fx) * field_[j] + fx * field_[j + 1]);
    const size_t nearest = (fy < 0.5 ? i : j) + (fx < 0.5 ? 0 : 1);
    in += dist_[nearest] <= 1.5f;
  }
  if (inliers) *inliers = in;
  return pts.empty() ? 0.0 : sum / static_cast<double>(pts.size());
}

double ScanMatcher::wallDistance(const Vec2& p) const {
  const double gx = (p.x() - origin_.x()) / resolution_, gy = (p.y() - origin_.y()) / resolution_;
  if (!(gx >= 0.0 && gy >= 0.0 && gx < width_ && gy < height_)) return std::numeric_limits<double>::infinity();
  return dist_[static_cast<size_t>(gy) * width_ + static_cast<size_t>(gx)] * resolution_;
}

std::vector<Vec2> ScanMatcher::wallReturns(const Scan& scan) const {
  // The wall-height returns on the floor plane, in the sensor frame, evenly by column.
  std::vector<Vec2> all;
  const double z_lo = options_.min_height - scan.sensor_height, z_hi = options_.max_height - scan.sensor_height;
  for (int col = 0; col < scan.cols; ++col)
    for (int row = 0; row < scan.rows; ++row) {
      const int i = scan.index(row, col);
      if (!(scan.range[i] > 0.0f)) continue;
      const Eigen::Vector3f& q = scan.points[i];
      if (!std::isfinite(q.x()) || q.z() < z_lo || q.z() > z_hi) continue;
      all.emplace_back(q.x(), q.y());
      break;  // the highest such return of the column (a wall over low clutter)
    }
  return all;
}

std::vector<Vec2> ScanMatcher::wallPoints(const Scan& scan) const {
  const std::vector<Vec2> all = wallReturns(scan);
  std::vector<Vec2> pts;
  const size_t keep = static_cast<size_t>(std::max(1, options_.max_points));
  for (size_t k = 0; k < all.size(); k += std::max<size_t>(1, all.size() / keep)) pts.push_back(all[k]);
  return pts;
}

ScanMatch ScanMatcher::match(const Scan& scan, const Pose2& guess) const {
  ScanMatch m;
  m.pose = m.best = guess;
  if (!hasMap()) {
    m.why = "no map yet";
    return m;
  }
  const std::vector<Vec2> pts = wallPoints(scan);
  m.points = static_cast<int>(pts.size());
  if (pts.size() < 30) {
    m.why = "too few wall-height returns (" + std::to_string(pts.size()) + ")";
    return m;
  }
  m.guess_score = scoreAt(pts, guess, nullptr);
  struct Candidate {
    Pose2 pose;
    double score;
  };
  std::vector<Candidate> cands;
  auto search = [&](const Pose2& centre, double half_xy, double step_xy, double half_yaw, double step_yaw) {
    cands.clear();
    const int nxy = static_cast<int>(std::round(half_xy / step_xy));
    const int nyaw = static_cast<int>(std::round(half_yaw / step_yaw));
    for (int a = -nyaw; a <= nyaw; ++a)
      for (int i = -nxy; i <= nxy; ++i)
        for (int j = -nxy; j <= nxy; ++j) {
          const Pose2 p{centre.x + i * step_xy, centre.y + j * step_xy, wrapAngle(centre.yaw + a * step_yaw)};
          cands.push_back({p, scoreAt(pts, p, nullptr)});
        }
    return std::max_element(cands.begin(), cands.end(),
                            [](const Candidate& x, const Candidate& y) { return x.score < y.score; })
        ->pose;
  };
  const Pose2 coarse = search(guess, options_.search_xy, options_.step_xy, options_.search_yaw, options_.step_yaw);
  const std::vector<Candidate> coarse_cands = cands;
  double coarse_best = 0.0;
  for (const Candidate& c : coarse_cands) coarse_best = std::max(coarse_best, c.score);
  const Pose2 fine = search(coarse, options_.step_xy, options_.step_xy / 4, options_.step_yaw, options_.step_yaw / 2);
  int inliers = 0;
  m.best = fine;
  m.score = scoreAt(pts, fine, &inliers);
  m.inliers = static_cast<double>(inliers) / pts.size();
  if (m.inliers < options_.min_inliers) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "only %.0f %% of the returns lie on the map's walls", 100.0 * m.inliers);
    m.why = buf;
    return m;
  }
  // How well is it constrained? The spread of the coarse grid's poses that
  // score nearly as well as its best (a corridor: along the corridor).
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Vec2 mean(0.0, 0.0);
  int n = 0;
  const double cut = coarse_best * (1.0 - options_.ambiguity);
  for (const Candidate& c : coarse_cands)
    if (c.score >= cut) {
      mean += c.pose.position();
      ++n;
    }
  mean /= n;
  for (const Candidate& c : coarse_cands)
    if (c.score >= cut) {
      const Vec2 d = c.pose.position() - mean;
      cov += d * d.transpose();
    }
  cov /= n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  const Vec2 delta = fine.position() - guess.position();
  Vec2 kept(0.0, 0.0);
  for (int k = 0; k < 2; ++k) {
    const Vec2 axis = es.eigenvectors().col(k);
    if (std::sqrt(std::max(0.0, es.eigenvalues()(k))) <= options_.max_spread) kept += axis * axis.dot(delta);
  }
  m.constrained_x = m.constrained_y = es.eigenvalues().maxCoeff() <= options_.max_spread * options_.max_spread;
  if (!m.constrained_x && es.eigenvalues().minCoeff() <= options_.max_spread * options_.max_spread) {
    // One direction only: which map axis it is nearer.
    const Vec2 axis = es.eigenvectors().col(0);
    m.constrained_x = std::abs(axis.x()) >= std::abs(axis.y());
    m.constrained_y = !m.constrained_x;
  }
  m.pose = {guess.x + kept.x(), guess.y + kept.y(), fine.yaw};
  m.ok = true;
  return m;
}

}  // namespace trolleybot::world_model
