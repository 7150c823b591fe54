#include "skills/planning/vehicle.h"

#include <algorithm>
#include <limits>

namespace trolleybot::skills {

bool VehicleGeometry::isValid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(wheelbase > 0.0)) return fail("wheelbase must be positive");
  if (!(max_steer > 0.0 && max_steer < M_PI / 2)) return fail("max_steer must be in (0, 90) deg");
  if (!(width > 0.0 && front_overhang + rear_overhang > 0.0)) return fail("the footprint must have a positive size");
  return true;
}

double forwardTurnLength(const Pose2& from, const Vec2& to, double radius) {
  // The point in the robot's frame (x forward, y left).
  const double c = std::cos(from.yaw), s = std::sin(from.yaw);
  const double dx = to.x() - from.x, dy = to.y() - from.y;
  const double x = c * dx + s * dy, y = -s * dx + c * dy;
  const double straight = std::hypot(x, y);
  if (!(radius > 0.0)) return straight;
  // A left turn: the circle's centre at (0, r); the path leaves the circle
  // on the tangent through the point. A right turn is the mirror image.
  auto turnThenStraight = [&](double side_y) {
    const double ty = side_y - radius;
    const double d = std::hypot(x, ty);
    if (d < radius) return std::numeric_limits<double>::infinity();  // inside this circle
    const double leave = std::atan2(ty, x) - std::acos(radius / d);  // the tangent point's angle on the circle
    double arc = std::fmod(leave + M_PI / 2, 2.0 * M_PI);            // from the start's angle, −π/2
    if (arc < 0.0) arc += 2.0 * M_PI;
    if (arc > 2.0 * M_PI - 1e-9) arc = 0.0;
    return radius * arc + std::sqrt(d * d - radius * radius);
  };
  return std::max(straight, std::min(turnThenStraight(y), turnThenStraight(-y)));
}

CoveringCircles CoveringCircles::of(const VehicleGeometry& v, double inflation) {
  // n circles split the length L into n pieces of L/n; a circle through the
  // corners of its piece has r = sqrt((L/2n)² + (w/2)²) <= inflation·w/2.
  const double length = v.front_overhang + v.rear_overhang, hw = v.width / 2;
  const double max_half_piece = hw * std::sqrt(std::max(1e-6, inflation * inflation - 1.0));
  const int n = std::max(1, static_cast<int>(std::ceil(length / (2.0 * max_half_piece))));
  CoveringCircles c;
  const double piece = length / n;
  c.radius = std::sqrt(0.25 * piece * piece + hw * hw);
  for (int i = 0; i < n; ++i) c.offsets.push_back(-v.rear_overhang + (i + 0.5) * piece);
  return c;
}

VehicleGeometry vehicleGeometryOf(const RobotBase& base) {
  VehicleGeometry v;
  v.wheelbase = base.wheelbase;
  v.max_steer = base.max_steer;
  v.rear_overhang = base.rear_overhang;
  v.front_overhang = base.front_overhang;
  v.width = base.width;
  return v;
}

}  // namespace trolleybot::skills
