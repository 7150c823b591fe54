#include "hw/sim/world.h"

#include <algorithm>
#include <cmath>

namespace trolleybot::hw::sim {

const char* toString(PointClass c) {
  switch (c) {
    case PointClass::kNone: return "none";
    case PointClass::kFloor: return "floor";
    case PointClass::kCeiling: return "ceiling";
    case PointClass::kWall: return "wall";
    case PointClass::kObstacle: return "obstacle";
    case PointClass::kPillar: return "pillar";
    case PointClass::kTrolley: return "trolley";
    case PointClass::kPerson: return "person";
  }
  return "none";
}

bool parseSolidClass(const std::string& s, PointClass* out) {
  if (s == "wall")
    *out = PointClass::kWall;
  else if (s == "obstacle")
    *out = PointClass::kObstacle;
  else if (s == "pillar")
    *out = PointClass::kPillar;
  else
    return false;
  return true;
}

Prism Doorway::closed() const {
  Prism door = Prism::wall(a, b, thickness);
  door.z_min = 0.0;
  door.z_max = height;
  return door;
}

Prism Prism::box(const Vec2& center, const Vec2& size, double yaw, double z_min, double z_max, PointClass label) {
  Prism p;
  p.shape = Shape::kBox;
  p.center = center;
  p.half_extent = 0.5 * size;
  p.yaw = yaw;
  p.z_min = z_min;
  p.z_max = z_max;
  p.label = label;
  return p;
}

Prism Prism::cylinder(const Vec2& center, double radius, double z_min, double z_max, PointClass label) {
  Prism p;
  p.shape = Shape::kCylinder;
  p.center = center;
  p.radius = radius;
  p.z_min = z_min;
  p.z_max = z_max;
  p.label = label;
  return p;
}

Prism Prism::wall(const Vec2& a, const Vec2& b, double thickness) {
  const Vec2 d = b - a;
  return box(0.5 * (a + b), {d.norm() + thickness, thickness}, std::atan2(d.y(), d.x()), 0.0, kToCeiling,
             PointClass::kWall);
}

Polygon2 Prism::footprint() const {
  if (shape == Shape::kBox) {
    const Pose2 pose{center.x(), center.y(), yaw};
    return transformPolygon(pose, rectanglePolygon(-half_extent, half_extent));
  }
  Polygon2 poly;
  const int n = 16;
  const double r = radius / std::cos(M_PI / n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    poly.push_back(center + r * Vec2(std::cos(a), std::sin(a)));
  }
  return poly;
}

double Prism::boundingRadius() const { return shape == Shape::kBox ? half_extent.norm() : radius; }

bool Prism::contains(const Vec2& p) const {
  if (shape == Shape::kCylinder) return (p - center).squaredNorm() <= radius * radius;
  const Vec2 q = Pose2{center.x(), center.y(), yaw}.inverseTransform(p);
  return std::abs(q.x()) <= half_extent.x() && std::abs(q.y()) <= half_extent.y();
}

double World::ceilingAt(const Vec2& p) const {
  for (auto it = ceiling_regions.rbegin(); it != ceiling_regions.rend(); ++it) {
    if (pointInPolygon(it->polygon, p)) return it->height;
  }
  return default_ceiling;
}

double World::maxCeiling() const {
  double h = default_ceiling;
  for (const auto& r : ceiling_regions) h = std::max(h, r.height);
  return h;
}

void World::fitBounds(double margin) {
  Vec2 lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Vec2 hi = -lo;
  auto grow = [&](const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& s : solids)
    for (const auto& v : s.footprint()) grow(v);
  for (const auto& t : trolleys) grow(t.pose.position());
  grow(dock.pose.position());
  grow(start.position());
  bounds_min = lo - Vec2(margin, margin);
  bounds_max = hi + Vec2(margin, margin);
}

}  // namespace trolleybot::hw::sim
