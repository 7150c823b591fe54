#include "hw/sim/reachability.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <queue>

#include "common/errors.h"

namespace trolleybot::hw::sim {

CarReachability::CarReachability(const FloorGrid& floor, const BaseRectangle& body, double turning_radius,
                                 const std::vector<Pose2>& from, const CarReachOptions& options)
    : floor_(floor),
      margin_(options.margin),
      cell_(options.cell),
      origin_(floor.origin()),
      headings_(options.headings) {
  if (!(turning_radius > 0.0) || !(cell_ > 0.0) || headings_ < 4 || !(body.width > 0.0) ||
      !(body.front + body.rear > 0.0))
    throw InputError("CarReachability", "needs a positive turning radius, cell, body and at least 4 headings");
  // Distance field of the floor raster, the grid's border counting as solid.
  const int fx = floor.nx(), fy = floor.ny();
  cv::Mat free_img(fy + 2, fx + 2, CV_8U, cv::Scalar(0));
  for (int y = 0; y < fy; ++y)
    for (int x = 0; x < fx; ++x) free_img.at<uint8_t>(y + 1, x + 1) = floor.freeMask()[static_cast<size_t>(y) * fx + x];
  cv::Mat dist;
  cv::distanceTransform(free_img, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  distance_.assign(static_cast<size_t>(fx) * fy, 0.0f);
  const double res = floor.resolution();
  for (int y = 0; y < fy; ++y)
    for (int x = 0; x < fx; ++x)
      distance_[static_cast<size_t>(y) * fx + x] =
          static_cast<float>(std::max(0.0, dist.at<float>(y + 1, x + 1) * res - 0.5 * res));

  // Circles along the axis that cover the rectangle with at most 2 cm of
  // bulge beside it (the planner's are 5 % of the half width).
  const double half = 0.5 * body.width, length = body.front + body.rear;
  const double half_span = std::sqrt(std::pow(half + 0.02, 2) - half * half);
  const int n = std::max(1, static_cast<int>(std::ceil(length / (2.0 * half_span))));
  radius_ = std::hypot(half, length / (2.0 * n));
  for (int i = 0; i < n; ++i) offsets_.push_back(-body.rear + length * (2 * i + 1) / (2.0 * n));
  centre_offset_ = 0.5 * (body.front - body.rear);
  bounding_radius_ = std::hypot(half, 0.5 * length);

  const Vec2 ext(fx * res, fy * res);
  nx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_)));
  visited_.assign(static_cast<size_t>(nx_) * ny_ * headings_, 0);

  // The ten moves (full and half lock either way or straight, forward and
  // in reverse) as poses relative to the state they leave, every 0.1 m along
  // them: an arc at full lock turns by one heading bin; the half-lock ones
  // shift the body sideways by less, to line it up with a narrow door.
  const double bin = 2.0 * M_PI / headings_;
  const double step = turning_radius * bin;
  const int sub = std::max(1, static_cast<int>(std::ceil(step / 0.1)));
  struct Sample {
    double dx, dy, c, s, dyaw;
  };
  std::vector<std::vector<Sample>> moves;
  for (int dir : {1, -1})
    for (double steer : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
      std::vector<Sample> m;
      for (int k = 1; k <= sub; ++k) {
        const double len = dir * step * k / sub;
        const double dyaw = steer * len / turning_radius;
        const double dx = steer == 0.0 ? len : turning_radius * std::sin(dyaw) / steer;
        const double dy = steer == 0.0 ? 0.0 : turning_radius * (1.0 - std::cos(dyaw)) / steer;
        m.push_back({dx, dy, std::cos(dyaw), std::sin(dyaw), dyaw});
      }
      moves.push_back(std::move(m));
    }
  auto cellOf = [&](double x, double y, int* ix, int* iy) {
    *ix = static_cast<int>(std::floor((x - origin_.x()) / cell_));
    *iy = static_cast<int>(std::floor((y - origin_.y()) / cell_));
    return *ix >= 0 && *iy >= 0 && *ix < nx_ && *iy < ny_;
  };
  std::deque<Pose2> queue;
  for (const Pose2& f : from) {
    int ix = 0, iy = 0;
    if (!cellOf(f.x, f.y, &ix, &iy)) continue;
    uint8_t& v = visited_[key(ix, iy, headingBin(f.yaw))];
    if (v) continue;
    v = 1;
    ++states_;
    queue.push_back(f);
  }
  while (!queue.empty()) {
    const Pose2 s = queue.front();
    queue.pop_front();
    const double c0 = std::cos(s.yaw), s0 = std::sin(s.yaw);
    // In the open one look settles all ten moves: no point of the body moves
    // by more than the step plus its swing (the half diagonal times the turn).
    const bool open_all = clearance({s.x + centre_offset_ * c0, s.y + centre_offset_ * s0}) >=
                          bounding_radius_ + margin_ + step + (bounding_radius_ + std::abs(centre_offset_)) * bin;
    for (const auto& m : moves) {
      bool ok = true;
      double x = s.x, y = s.y;
      for (size_t k = 0; k < m.size() && ok; ++k) {
        if (open_all && k + 1 < m.size()) continue;
        x = s.x + c0 * m[k].dx - s0 * m[k].dy;
        y = s.y + s0 * m[k].dx + c0 * m[k].dy;
        ok = open_all || fits(x, y, c0 * m[k].c - s0 * m[k].s, s0 * m[k].c + c0 * m[k].s);
      }
      int ix = 0, iy = 0;
      if (!ok || !cellOf(x, y, &ix, &iy)) continue;
      const double yaw = s.yaw + m.back().dyaw;
      uint8_t& v = visited_[key(ix, iy, headingBin(yaw))];
      if (v) continue;
      v = 1;
      ++states_;
      queue.push_back({x, y, wrapAngle(yaw)});
    }
  }
}

int CarReachability::headingBin(double yaw) const {
  const double bin = 2.0 * M_PI / headings_;
  int h = static_cast<int>(std::lround(wrapAngle(yaw) / bin)) % headings_;
  return h < 0 ? h + headings_ : h;
}

bool CarReachability::fits(const Pose2& pose) const {
  return fits(pose.x, pose.y, std::cos(pose.yaw), std::sin(pose.yaw));
}

double CarReachability::clearance(const Vec2& c) const {
  // Bilinear in the distance field (between cell centres); -1 off the raster.
  const double res = floor_.resolution();
  const int fx = floor_.nx(), fy = floor_.ny();
  const double gx = (c.x() - origin_.x()) / res - 0.5, gy = (c.y() - origin_.y()) / res - 0.5;
  const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= fx || y0 + 1 >= fy) return -1.0;
  const double tx = gx - x0, ty = gy - y0;
  auto d = [&](int x, int y) { return static_cast<double>(distance_[static_cast<size_t>(y) * fx + x]); };
  return (1 - ty) * ((1 - tx) * d(x0, y0) + tx * d(x0 + 1, y0)) +
         ty * ((1 - tx) * d(x0, y0 + 1) + tx * d(x0 + 1, y0 + 1));
}

bool CarReachability::fits(double px, double py, double cos_yaw, double sin_yaw) const {
  const Vec2 axis(cos_yaw, sin_yaw);
  const Vec2 position(px, py);
  // In the open one look at the middle of the body settles it.
  if (clearance(position + centre_offset_ * axis) >= bounding_radius_ + margin_) return true;
  for (double off : offsets_)
    if (clearance(position + off * axis) < radius_ + margin_) return false;
  return true;
}

bool CarReachability::reached(const Pose2& pose, double heading_tolerance) const {
  const int cx = static_cast<int>(std::floor((pose.x - origin_.x()) / cell_));
  const int cy = static_cast<int>(std::floor((pose.y - origin_.y()) / cell_));
  const double bin = 2.0 * M_PI / headings_;
  const int spread = static_cast<int>(std::floor(heading_tolerance / bin));
  const int h0 = headingBin(pose.yaw);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
      for (int dh = -spread; dh <= spread; ++dh)
        if (visited_[key(x, y, ((h0 + dh) % headings_ + headings_) % headings_)]) return true;
    }
  return false;
}

std::vector<uint8_t> CarReachability::floorNear(double within) const {
  // Distance through free floor (8-neighbour steps, Dijkstra) from the floor
  // cells holding a reached lattice cell's centre: near through a door, not
  // through a wall.
  const int fx = floor_.nx(), fy = floor_.ny();
  const double res = floor_.resolution();
  std::vector<float> dist(floor_.size(), std::numeric_limits<float>::infinity());
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix) {
      bool any = false;
      for (int h = 0; h < headings_ && !any; ++h) any = visited_[key(ix, iy, h)] != 0;
      if (!any) continue;
      const int c = floor_.cellIndex(origin_ + Vec2((ix + 0.5) * cell_, (iy + 0.5) * cell_));
      if (!floor_.isFree(c) || dist[c] == 0.0f) continue;
      dist[c] = 0.0f;
      open.push({0.0f, c});
    }
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[c]) continue;
    const int x = c % fx, y = c / fx;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if ((dx == 0 && dy == 0) || xx < 0 || yy < 0 || xx >= fx || yy >= fy) continue;
        const int n = yy * fx + xx;
        const float nd = d + static_cast<float>(res * ((dx != 0 && dy != 0) ? M_SQRT2 : 1.0));
        if (!floor_.isFree(n) || nd > within || nd >= dist[n]) continue;
        dist[n] = nd;
        open.push({nd, n});
      }
  }
  std::vector<uint8_t> out(floor_.size(), 0);
  for (size_t i = 0; i < out.size(); ++i) out[i] = dist[i] <= within ? 1 : 0;
  return out;
}

std::vector<uint8_t> drivableFloor(const FloorGrid& grid, const World& world, const RobotBase& base, double within) {
  const CarReachability reach(grid, bodyRectangle(base), turningRadius(base), {world.start});
  return reach.floorNear(within);
}

}  // namespace trolleybot::hw::sim
