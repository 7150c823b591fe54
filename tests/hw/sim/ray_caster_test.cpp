#include "hw/sim/ray_caster.h"

#include <gtest/gtest.h>

#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

using testing::boxRoom;

TEST(RayCaster, HorizontalRayHitsWallFaceAtKnownDistance) {
  World w = boxRoom(10.0, 6.0);
  RayCaster rc(w);
  // From (2, 3) towards +x the inner face of the wall at x = 10 is at x = 9.9.
  const RayHit hit = rc.cast({2.0, 3.0, 1.0}, 0.0, 0.0, 20.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 7.9, 1e-9);
  EXPECT_EQ(hit.label, PointClass::kWall);
  EXPECT_NEAR(hit.z, 1.0, 1e-12);
}

TEST(RayCaster, DiagonalRayHitsBoxCornerRegion) {
  World w = boxRoom(10.0, 10.0);
  w.solids.push_back(Prism::box({5.0, 5.0}, {2.0, 2.0}, 0.0, 0.0, 1.5, PointClass::kObstacle));
  w.fitBounds();
  RayCaster rc(w);
  // At 45° from (1, 1) the ray reaches the corner (4, 4) after 3·√2 m.
  const RayHit hit = rc.cast({1.0, 1.0, 1.0}, M_PI / 4, 0.0, 20.0);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.distance, 3.0 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(hit.label, PointClass::kObstacle);
  // A ray aimed just past the corner misses the box and reaches the far wall.
  const RayHit miss = rc.cast({1.0, 1.0, 1.0}, M_PI / 4 + 0.35, 0.0, 20.0);
  ASSERT_TRUE(miss.hit);
  EXPECT_EQ(miss.label, PointClass::kWall);
}

TEST(RayCaster, RotatedBoxAndCylinder) {
  World w = boxRoom(20.0, 10.0);
  // A 2 m square turned by 45°: its near vertex is √2 m before its centre.
  w.solids.push_back(Prism::box({6.0, 5.0}, {2.0, 2.0}, M_PI / 4, 0.0, kToCeiling, PointClass::kObstacle));
  w.solids.push_back(Prism::cylinder({12.0, 2.0}, 0.5, 0.0, kToCeiling, PointClass::kPillar));
  w.fitBounds();
  RayCaster rc(w);
  EXPECT_NEAR(rc.cast({1.0, 5.0, 1.0}, 0.0, 0.0, 30.0).distance, 5.0 - std::sqrt(2.0), 1e-9);
  const RayHit c = rc.cast({1.0, 2.0, 1.0}, 0.0, 0.0, 30.0);
  EXPECT_NEAR(c.distance, 10.5, 1e-9);
  EXPECT_EQ(c.label, PointClass::kPillar);
}

TEST(RayCaster, FloorAndCeilingAtKnownElevations) {
  World w = boxRoom(40.0, 40.0, 3.0);
  RayCaster rc(w);
  // Sensor at 1 m: a beam at -30° meets the floor after 1/tan(30°) m.
  const RayHit f = rc.cast({20.0, 20.0, 1.0}, 0.3, -M_PI / 6, 20.0);
  ASSERT_TRUE(f.hit);
  EXPECT_EQ(f.label, PointClass::kFloor);
  EXPECT_NEAR(f.distance, 1.0 / std::tan(M_PI / 6), 1e-9);
  EXPECT_NEAR(f.z, 0.0, 1e-9);
  // +45° meets the 3 m ceiling after 2 m.
  const RayHit c = rc.cast({20.0, 20.0, 1.0}, 1.0, M_PI / 4, 20.0);
  ASSERT_TRUE(c.hit);
  EXPECT_EQ(c.label, PointClass::kCeiling);
  EXPECT_NEAR(c.distance, 2.0, 1e-9);
  EXPECT_NEAR(c.z, 3.0, 1e-9);
}

TEST(RayCaster, BeyondMaxRangeIsNoReturn) {
  World w = boxRoom(40.0, 40.0, 10.0);
  RayCaster rc(w);
  const RayHit h = rc.cast({5.0, 20.0, 1.0}, 0.0, 0.0, 10.0);  // wall 34.9 m away
  EXPECT_FALSE(h.hit);
  // A steep beam that would meet the floor at 1.73 m is within range.
  EXPECT_TRUE(rc.cast({5.0, 20.0, 1.0}, 0.0, -M_PI / 6, 10.0).hit);
}

TEST(RayCaster, TwoCeilingHeightsAndTheStepFace) {
  World w = boxRoom(30.0, 10.0, 3.0);
  // x > 10 has a 6 m ceiling.
  w.ceiling_regions.push_back({rectanglePolygon({10.0, 0.0}, {30.0, 10.0}), 6.0});
  RayCaster rc(w);
  // Under the high ceiling, +45° from 1 m reaches z = 6 after 5 m.
  const RayHit hi = rc.cast({15.0, 5.0, 1.0}, 0.0, M_PI / 4, 20.0);
  EXPECT_EQ(hi.label, PointClass::kCeiling);
  EXPECT_NEAR(hi.z, 6.0, 1e-9);
  // From under the high ceiling looking back (−x) at 20°: at x = 10 the beam is at
  // 1 + 5·tan(20°) = 2.82 m < 3 m, so it passes under the step and meets the low
  // ceiling at 2 / tan(20°) = 5.49 m.
  const RayHit low = rc.cast({15.0, 5.0, 1.0}, M_PI, 20.0 * M_PI / 180, 20.0);
  EXPECT_EQ(low.label, PointClass::kCeiling);
  EXPECT_NEAR(low.z, 3.0, 1e-9);
  EXPECT_NEAR(low.distance, 2.0 / std::tan(20.0 * M_PI / 180), 1e-9);
  // At 40° it is at 1 + 5·tan(40°) = 5.2 m at x = 10: it hits the step face there.
  const RayHit step = rc.cast({15.0, 5.0, 1.0}, M_PI, 40.0 * M_PI / 180, 20.0);
  EXPECT_EQ(step.label, PointClass::kCeiling);
  EXPECT_NEAR(step.distance, 5.0, 1e-9);
}

TEST(RayCaster, LowObstacleTopAndOverTheTop) {
  World w = boxRoom(20.0, 10.0, 3.0);
  w.solids.push_back(Prism::box({6.0, 5.0}, {2.0, 2.0}, 0.0, 0.0, 0.5, PointClass::kObstacle));
  w.fitBounds();
  RayCaster rc(w);
  // Horizontal at 1 m passes over the 0.5 m box.
  EXPECT_EQ(rc.cast({1.0, 5.0, 1.0}, 0.0, 0.0, 30.0).label, PointClass::kWall);
  // Down at atan(0.5/4.5): reaches z = 0.5 at x = 5.5, i.e. on the box top.
  const double e = -std::atan2(0.5, 4.5);
  const RayHit top = rc.cast({1.0, 5.0, 1.0}, 0.0, e, 30.0);
  EXPECT_EQ(top.label, PointClass::kObstacle);
  EXPECT_NEAR(top.distance, 4.5, 1e-9);
  EXPECT_NEAR(top.z, 0.5, 1e-9);
}

}  // namespace
}  // namespace trolleybot::hw::sim
