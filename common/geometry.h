#pragma once
/// Small 2D value types used by every module: poses, segments, polygons.

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace trolleybot {

using Vec2 = Eigen::Vector2d;

/// Wraps an angle to (-pi, pi].
double wrapAngle(double a);

/// A planar pose: position and heading (yaw, rad, counter-clockwise from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  Vec2 position() const { return {x, y}; }
  /// Maps a point from this pose's frame to the parent frame.
  Vec2 transform(const Vec2& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  /// Maps a point from the parent frame into this pose's frame.
  Vec2 inverseTransform(const Vec2& p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    const double dx = p.x() - x, dy = p.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
  /// The pose that composed with this one gives the identity.
  Pose2 inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-c * x - s * y, s * x - c * y, wrapAngle(-yaw)};
  }
  /// this ∘ other (other expressed in this frame).
  Pose2 compose(const Pose2& other) const {
    const Vec2 p = transform(other.position());
    return {p.x(), p.y(), wrapAngle(yaw + other.yaw)};
  }
  bool isFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw); }
};

/// A line segment from a to b.
struct Segment2 {
  Vec2 a;
  Vec2 b;
  double length() const { return (b - a).norm(); }
};

/// A simple polygon, vertices in order (either orientation).
using Polygon2 = std::vector<Vec2>;

/// Signed area (positive when counter-clockwise).
double signedArea(const Polygon2& poly);
/// Even-odd point-in-polygon test.
bool pointInPolygon(const Polygon2& poly, const Vec2& p);
/// Distance from p to the segment.
double distanceToSegment(const Vec2& p, const Segment2& s);
/// Distance from p to the polygon's boundary.
double distanceToPolygonBoundary(const Polygon2& poly, const Vec2& p);
/// Whether two convex polygons overlap (separating-axis theorem).
bool convexPolygonsOverlap(const Polygon2& a, const Polygon2& b);
/// Whether a convex polygon and a disc overlap.
bool convexPolygonIntersectsDisc(const Polygon2& poly, const Vec2& centre, double radius);
/// Transforms each vertex of a polygon by a pose.
Polygon2 transformPolygon(const Pose2& pose, const Polygon2& poly);
/// An axis-aligned rectangle [min, max] as a counter-clockwise polygon.
Polygon2 rectanglePolygon(const Vec2& min, const Vec2& max);

/// Ray parameter t (distance along the unit direction) where the ray
/// origin + t*dir crosses segment [a, b], or a negative value if it does not.
double raySegmentIntersection(const Vec2& origin, const Vec2& dir, const Vec2& a, const Vec2& b);

}  // namespace trolleybot
