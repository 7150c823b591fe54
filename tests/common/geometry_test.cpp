#include "common/geometry.h"

#include <gtest/gtest.h>

namespace trolleybot {
namespace {

TEST(Geometry, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5), 0.5, 1e-12);
  EXPECT_NEAR(wrapAngle(-2 * M_PI - 0.25), -0.25, 1e-12);
}

TEST(Geometry, PoseComposeAndInverseAreConsistent) {
  const Pose2 a{1.0, 2.0, M_PI / 2};
  const Vec2 p = a.transform({1.0, 0.0});
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 3.0, 1e-12);
  const Vec2 q = a.inverseTransform(p);
  EXPECT_NEAR(q.x(), 1.0, 1e-12);
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
  const Pose2 b = a.compose({1.0, 0.0, M_PI / 2});
  EXPECT_NEAR(b.x, 1.0, 1e-12);
  EXPECT_NEAR(b.y, 3.0, 1e-12);
  EXPECT_NEAR(b.yaw, M_PI, 1e-12);
}

TEST(Geometry, PolygonAreaAndContainment) {
  const Polygon2 sq = rectanglePolygon({0, 0}, {2, 3});
  EXPECT_NEAR(signedArea(sq), 6.0, 1e-12);
  Polygon2 cw(sq.rbegin(), sq.rend());
  EXPECT_NEAR(signedArea(cw), -6.0, 1e-12);
  EXPECT_TRUE(pointInPolygon(sq, {1.0, 1.0}));
  EXPECT_FALSE(pointInPolygon(sq, {2.5, 1.0}));
  EXPECT_NEAR(distanceToPolygonBoundary(sq, {1.0, 1.0}), 1.0, 1e-12);
}

TEST(Geometry, SeparatingAxisOverlap) {
  const Polygon2 a = rectanglePolygon({0, 0}, {1, 1});
  EXPECT_TRUE(convexPolygonsOverlap(a, rectanglePolygon({0.9, 0.9}, {2, 2})));
  EXPECT_FALSE(convexPolygonsOverlap(a, rectanglePolygon({1.1, 0}, {2, 1})));
  // A diamond whose bounding box overlaps the square but which does not.
  const Polygon2 diamond{{2.0, 1.0}, {2.6, 1.6}, {2.0, 2.2}, {1.4, 1.6}};
  EXPECT_FALSE(convexPolygonsOverlap(a, diamond));
  EXPECT_TRUE(convexPolygonIntersectsDisc(a, {1.5, 0.5}, 0.6));
  EXPECT_FALSE(convexPolygonIntersectsDisc(a, {1.5, 0.5}, 0.4));
}

TEST(Geometry, RaySegmentIntersection) {
  EXPECT_NEAR(raySegmentIntersection({0, 0}, {1, 0}, {3, -1}, {3, 1}), 3.0, 1e-12);
  EXPECT_LT(raySegmentIntersection({0, 0}, {-1, 0}, {3, -1}, {3, 1}), 0.0);
  EXPECT_LT(raySegmentIntersection({0, 0}, {1, 0}, {3, 0.5}, {3, 1}), 0.0);
}

}  // namespace
}  // namespace trolleybot
