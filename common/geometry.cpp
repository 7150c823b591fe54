#include "common/geometry.h"

#include <algorithm>
#include <limits>

namespace trolleybot {

double wrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

double signedArea(const Polygon2& poly) {
  double s = 0.0;
  for (size_t i = 0, n = poly.size(); i < n; ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = poly[(i + 1) % n];
    s += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * s;
}

bool pointInPolygon(const Polygon2& poly, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, n = poly.size(), j = n - 1; i < n; j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double distanceToSegment(const Vec2& p, const Segment2& s) {
  const Vec2 d = s.b - s.a;
  const double l2 = d.squaredNorm();
  double t = l2 > 0.0 ? (p - s.a).dot(d) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (s.a + t * d - p).norm();
}

double distanceToPolygonBoundary(const Polygon2& poly, const Vec2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = poly.size(); i < n; ++i) {
    best = std::min(best, distanceToSegment(p, {poly[i], poly[(i + 1) % n]}));
  }
  return best;
}

namespace {
bool separatedAlongEdgesOf(const Polygon2& a, const Polygon2& b) {
  for (size_t i = 0, n = a.size(); i < n; ++i) {
    const Vec2 e = a[(i + 1) % n] - a[i];
    const Vec2 axis(-e.y(), e.x());
    double amin = std::numeric_limits<double>::infinity(), amax = -amin;
    double bmin = amin, bmax = -amin;
    for (const Vec2& p : a) {
      const double v = axis.dot(p);
      amin = std::min(amin, v);
      amax = std::max(amax, v);
    }
    for (const Vec2& p : b) {
      const double v = axis.dot(p);
      bmin = std::min(bmin, v);
      bmax = std::max(bmax, v);
    }
    if (amax < bmin || bmax < amin) return true;
  }
  return false;
}
}  // namespace

bool convexPolygonsOverlap(const Polygon2& a, const Polygon2& b) {
  if (a.empty() || b.empty()) return false;
  return !separatedAlongEdgesOf(a, b) && !separatedAlongEdgesOf(b, a);
}

bool convexPolygonIntersectsDisc(const Polygon2& poly, const Vec2& centre, double radius) {
  if (poly.empty()) return false;
  if (pointInPolygon(poly, centre)) return true;
  return distanceToPolygonBoundary(poly, centre) < radius;
}

Polygon2 transformPolygon(const Pose2& pose, const Polygon2& poly) {
  Polygon2 out;
  out.reserve(poly.size());
  for (const Vec2& p : poly) out.push_back(pose.transform(p));
  return out;
}

Polygon2 rectanglePolygon(const Vec2& min, const Vec2& max) {
  return {{min.x(), min.y()}, {max.x(), min.y()}, {max.x(), max.y()}, {min.x(), max.y()}};
}

double raySegmentIntersection(const Vec2& origin, const Vec2& dir, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double denom = dir.x() * e.y() - dir.y() * e.x();
  if (std::abs(denom) < 1e-12) return -1.0;
  const Vec2 w = a - origin;
  const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
  const double u = (w.x() * dir.y() - w.y() * dir.x()) / denom;
  if (t < 0.0 || u < 0.0 || u > 1.0) return -1.0;
  return t;
}

}  // namespace trolleybot
