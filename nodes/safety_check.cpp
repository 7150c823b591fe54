#include "nodes/safety_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::nodes {

double footprintDistance(const Polygon2& footprint, const std::vector<Vec2>& points,
                         const std::vector<Polygon2>* ignore, double reach, Vec2* nearest) {
  // Points farther from the footprint's centre than its corners plus the
  // reach cannot be within the reach (the exact test below is the cost).
  Vec2 centre(0, 0);
  for (const Vec2& corner : footprint) centre += corner;
  centre /= static_cast<double>(std::max<size_t>(1, footprint.size()));
  double radius2 = 0.0;
  for (const Vec2& corner : footprint) radius2 = std::max(radius2, (corner - centre).squaredNorm());
  const double far = std::sqrt(radius2) + reach + 1e-6;
  double best = std::numeric_limits<double>::infinity();
  for (const Vec2& p : points) {
    if ((p - centre).squaredNorm() > far * far) continue;
    const bool inside = pointInPolygon(footprint, p);
    const double d = inside ? -distanceToPolygonBoundary(footprint, p) : distanceToPolygonBoundary(footprint, p);
    if (d >= reach || d >= best) continue;
    bool ignored = false;
    if (ignore)
      for (const Polygon2& area : *ignore) ignored = ignored || pointInPolygon(area, p);
    if (ignored) continue;
    best = d;
    if (nearest) *nearest = p;
  }
  return best;
}

double bodyDistance(const std::vector<Polygon2>& parts, const Pose2& pose, const std::vector<Vec2>& points,
                    const std::vector<Polygon2>* ignore, double reach, Vec2* nearest) {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon2& part : parts) {
    Vec2 p;
    const double d = footprintDistance(transformPolygon(pose, part), points, ignore, reach, &p);
    if (d < best) {
      best = d;
      if (nearest) *nearest = p;
    }
  }
  return best;
}

bool commandUnsafe(const RobotBase& base, const skills::VehicleGeometry& g, const SafetyCheckInput& in,
                   const skills::ControlCommand& cmd) {
  return commandUnsafe(base, std::vector<Polygon2>{g.footprint()}, in, cmd);
}

bool commandUnsafe(const RobotBase& base, const std::vector<Polygon2>& parts, const SafetyCheckInput& in,
                   const skills::ControlCommand& cmd) {
  if (std::abs(cmd.speed) < 1e-3 || !in.points || in.points->empty()) return false;
  // The footprint along the arc of the commanded steering angle (a bicycle
  // at constant curvature) over this period and a stop from the commanded
  // speed, in steps of 5 cm: the nearest it comes.
  const double v = cmd.speed;
  const double reach = std::abs(v) * in.period + v * v / (2.0 * base.max_decel);
  Pose2 ahead = in.pose;
  const double sign = v > 0 ? 1.0 : -1.0;
  const double kappa = std::tan(std::clamp(cmd.steer, -base.max_steer, base.max_steer)) / base.wheelbase;
  double d_ahead = std::numeric_limits<double>::infinity();
  for (double s = 0.0; s < reach; s += 0.05) {
    const double ds = sign * std::min(0.05, reach - s);
    ahead = {ahead.x + ds * std::cos(ahead.yaw + 0.5 * ds * kappa),
             ahead.y + ds * std::sin(ahead.yaw + 0.5 * ds * kappa), ahead.yaw + ds * kappa};
    d_ahead = std::min(d_ahead, bodyDistance(parts, ahead, *in.points, in.ignore, in.margin));
  }
  if (d_ahead >= in.margin) return false;
  // Within the margin there: unsafe unless the robot is already as near now.
  const double d_now = bodyDistance(parts, in.pose, *in.points, in.ignore, in.margin);
  if (d_ahead < 0.5 * in.margin) return !(d_ahead > d_now);
  return d_ahead < d_now - 1e-4;
}

bool SafetyStopPatience::stop(double now, double period) {
  new_episode_ = now - last_ > 0.5;
  if (new_episode_) ++episodes_;
  last_ = now;
  recent_.push_back({now, period});
  stopped_ += period;
  while (!recent_.empty() && recent_.front().first < now - 2.0 * patience_ + 1e-9) {
    stopped_ -= recent_.front().second;
    recent_.pop_front();
  }
  if (stopped_ + 1e-9 < patience_) return false;
  recent_.clear();
  stopped_ = 0.0;
  return true;
}

}  // namespace trolleybot::nodes
