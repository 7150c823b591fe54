// The executive's safety check on a wall of returns beside the robot: a
// command towards a return within the margin stops (steering away too: the
// rear overhang swings in), one along or away from a return the robot
// already stands that near passes, a fast approach from
// afar stops before the margin, and returns in an ignored area never stop.

#include "nodes/safety_check.h"
#include "nodes/safety_guard.h"

#include <gtest/gtest.h>

#include <cmath>

#include "skills/navigator.h"

namespace trolleybot::nodes {
namespace {

struct SafetyScene {
  RobotBase base;
  skills::VehicleGeometry g = skills::vehicleGeometryOf(base);
  std::vector<Vec2> wall;  // returns every 2 cm along y = y_wall, x in [-3, 3]
  explicit SafetyScene(double y_wall) {
    for (double x = -3.0; x <= 3.0 + 1e-9; x += 0.02) wall.emplace_back(x, y_wall);
  }
  bool unsafe(const Pose2& pose, double speed, double steer, const std::vector<Polygon2>* ignore = nullptr) const {
    SafetyCheckInput in;
    in.pose = pose;
    in.margin = 0.03;
    in.points = &wall;
    in.ignore = ignore;
    return commandUnsafe(base, g, in, {speed, steer});
  }
};

TEST(SafetyCheck, TowardsAReturnWithinTheMarginStopsAlongOrAwayFromItPasses) {
  // The robot's left side 2 cm from the wall: already inside the 3 cm margin.
  const double half = RobotBase{}.width / 2;
  const SafetyScene s(half + 0.02);
  const Pose2 pose{0.0, 0.0, 0.0};
  EXPECT_FALSE(s.unsafe(pose, 0.3, 0.0)) << "straight on along the wall comes no nearer";
  EXPECT_FALSE(s.unsafe(pose, -0.3, 0.0)) << "straight back along the wall comes no nearer";
  EXPECT_TRUE(s.unsafe(pose, 0.3, 0.3)) << "steering towards the wall";
  // Steering away swings the rear overhang into the wall (the body turns
  // about the rear axle): that stops too.
  EXPECT_TRUE(s.unsafe(pose, 0.3, -0.3));
  // Turned 3 degrees away from the wall, straight on leaves it.
  EXPECT_FALSE(s.unsafe({0.0, 0.0, -3.0 * M_PI / 180.0}, 0.3, 0.0));
  // Turned 3 degrees towards the wall, straight on closes in.
  EXPECT_TRUE(s.unsafe({0.0, 0.0, 3.0 * M_PI / 180.0}, 0.3, 0.0));
  // Standing still is never unsafe.
  EXPECT_FALSE(s.unsafe({0.0, 0.0, 3.0 * M_PI / 180.0}, 0.0, 0.3));
}

TEST(SafetyCheck, BelowHalfTheMarginOnlyMovingAwayPasses) {
  const double half = RobotBase{}.width / 2;
  const SafetyScene s(half + 0.01);  // 1 cm: below half of 3 cm
  EXPECT_TRUE(s.unsafe({0.0, 0.0, 0.0}, 0.3, 0.0)) << "along the wall at 1 cm stops";
  EXPECT_FALSE(s.unsafe({0.0, 0.0, -3.0 * M_PI / 180.0}, 0.3, 0.0)) << "heading away passes";
}

TEST(SafetyCheck, AFastApproachStopsBeforeTheMargin) {
  // The wall ahead, across the path, 0.6 m beyond the front bumper.
  RobotBase base;
  SafetyScene s(0.0);
  s.wall.clear();
  for (double y = -2.0; y <= 2.0 + 1e-9; y += 0.02) s.wall.emplace_back(base.front_overhang + 0.6, y);
  // From 1.5 m/s the stop takes 0.56 m plus 7.5 cm of this period: too near.
  EXPECT_TRUE(s.unsafe({0.0, 0.0, 0.0}, 1.5, 0.0));
  // From 0.5 m/s it takes 9 cm: safe; backing away is safe at any speed.
  EXPECT_FALSE(s.unsafe({0.0, 0.0, 0.0}, 0.5, 0.0));
  EXPECT_FALSE(s.unsafe({0.0, 0.0, 0.0}, -0.5, 0.0));
  // Returns inside an ignored area (the trolley approached) never stop it.
  const std::vector<Polygon2> ignore = {rectanglePolygon({base.front_overhang + 0.5, -3.0}, {5.0, 3.0})};
  EXPECT_FALSE(s.unsafe({0.0, 0.0, 0.0}, 1.5, 0.0, &ignore));
}

TEST(SafetyCheck, FootprintDistanceIsSignedAndLimitedToItsReach) {
  const Polygon2 box = rectanglePolygon({0.0, 0.0}, {1.0, 1.0});
  const std::vector<Vec2> points = {{0.5, 0.5}, {1.02, 0.5}};
  EXPECT_NEAR(footprintDistance(box, points, nullptr, 0.05), -0.5, 1e-9);  // the inside point
  const std::vector<Vec2> outside = {{1.02, 0.5}, {1.5, 0.5}};
  EXPECT_NEAR(footprintDistance(box, outside, nullptr, 0.05), 0.02, 1e-9);
  EXPECT_TRUE(std::isinf(footprintDistance(box, {{1.5, 0.5}}, nullptr, 0.05)));
  // The nearest point, for the trace: the inside one; untouched when none is within reach.
  Vec2 nearest(-1.0, -1.0);
  footprintDistance(box, {{1.02, 0.5}, {0.5, 0.5}, {1.5, 0.5}}, nullptr, 0.05, &nearest);
  EXPECT_NEAR((nearest - Vec2(0.5, 0.5)).norm(), 0.0, 1e-12);
  nearest = {-1.0, -1.0};
  footprintDistance(box, {{1.5, 0.5}}, nullptr, 0.05, &nearest);
  EXPECT_EQ(nearest, Vec2(-1.0, -1.0));
}

TEST(SafetyStopPatience, ARunOfStopsUsesThePatience) {
  SafetyStopPatience p(1.0);
  int gave_up_at = -1;
  for (int k = 0; k < 40 && gave_up_at < 0; ++k)
    if (p.stop(10.0 + 0.05 * k, 0.05)) gave_up_at = k;
  EXPECT_EQ(gave_up_at, 19);  // the 20th stopped period of 50 ms
  EXPECT_EQ(p.episodes(), 1);
}

TEST(SafetyStopPatience, CreepingBetweenSingleStopsUsesItToo) {
  // Every other period stopped (the pattern of a robot creeping along a
  // table at 3 cm): one episode, and the patience runs out after 2 s.
  SafetyStopPatience p(1.0);
  double gave_up_at = -1.0;
  for (int k = 0; k < 200 && gave_up_at < 0.0; k += 2)
    if (p.stop(0.05 * k, 0.05)) gave_up_at = 0.05 * k;
  EXPECT_NEAR(gave_up_at, 1.9, 1e-9);
  EXPECT_EQ(p.episodes(), 1);
}

TEST(SafetyStopPatience, StopsFarApartAreEpisodesThatNeverUseIt) {
  SafetyStopPatience p(1.0);
  for (int k = 0; k < 100; ++k) {
    // Three stopped periods every 0.8 s: three such runs, 0.45 s, in any 2 s.
    for (int j = 0; j < 3; ++j) EXPECT_FALSE(p.stop(0.8 * k + 0.05 * j, 0.05)) << k;
    EXPECT_LE(p.stoppedInWindow(), 0.45 + 1e-9);
  }
  EXPECT_EQ(p.episodes(), 100);
}

// A held trolley's returns (its outline's rails every 3 cm, as the LiDAR
// sees its near half) where the gripper really holds it, and an estimate
// 8 cm and 4° off (the camera's mean pose under a drifting odometry): the
// fit finds the outline that holds them, within a centimetre and a degree.
/// A held load's rails at `at`, 1 cm inside its outline (`back`, `front`,
/// `half` from its centre): the rear (handle) and the two sides, 3 cm apart.
std::vector<Vec2> railReturns(const Pose2& at, double back, double front, double half) {
  std::vector<Vec2> rails;
  for (double y = -half + 0.01; y <= half - 0.01; y += 0.03) rails.push_back(at.transform({-back + 0.01, y}));
  for (double x = -back + 0.01; x <= front - 0.01; x += 0.03) {
    rails.push_back(at.transform({x, -half + 0.01}));
    rails.push_back(at.transform({x, half - 0.01}));
  }
  return rails;
}

TEST(HeldLoad, TheLoadIsFittedToItsOwnReturnsNotTheCamerasEstimate) {
  const double back = 0.42, front = 0.37, half = 0.32;  // the outline grown by the margin
  auto outline = [&](const Pose2& at) { return transformPolygon(at, rectanglePolygon({-back, -half}, {front, half})); };
  const Pose2 truth{1.37, 0.03, 0.02};
  const std::vector<Vec2> returns = railReturns(truth, back, front, half);
  const Pose2 estimate{truth.x + 0.05, truth.y - 0.06, truth.yaw + 4.0 * M_PI / 180};
  const Pose2 fitted = fitHeldLoad(returns, estimate, 0.2, 12.0 * M_PI / 180, 15, outline);
  EXPECT_LT((fitted.position() - truth.position()).norm(), 0.015);
  EXPECT_LT(std::abs(wrapAngle(fitted.yaw - truth.yaw)), 1.5 * M_PI / 180);
  int inside = 0;
  for (const Vec2& q : returns) inside += pointInPolygon(outline(fitted), q);
  EXPECT_EQ(inside, static_cast<int>(returns.size()));
  // Too few returns, or an estimate that already holds them all: the estimate.
  const std::vector<Vec2> few(returns.begin(), returns.begin() + 10);
  const Pose2 kept = fitHeldLoad(few, estimate, 0.2, 0.2, 15, outline);
  EXPECT_EQ(kept.x, estimate.x);
  const Pose2 same = fitHeldLoad(returns, truth, 0.2, 0.2, 15, outline);
  EXPECT_EQ(same.x, truth.x);
  EXPECT_EQ(same.yaw, truth.yaw);
}

TEST(HeldLoad, AWallJustAheadIsNotTakenForTheLoadAcrossATurn) {
  // The load's rails (base frame) and a wall across the way 7 cm ahead of
  // the outline, in a scan before and one after the base turned 15° about
  // its axle. The wall is static in the world, so in the base frame it
  // turns by −15°; the load turns with the base and stays put.
  const double back = 0.42, front = 0.37, half = 0.32;
  auto outline = [&](const Pose2& at) { return transformPolygon(at, rectanglePolygon({-back, -half}, {front, half})); };
  const Pose2 truth{1.37, 0.0, 0.0};
  const std::vector<Vec2> rails = railReturns(truth, back, front, half);
  auto wallSeen = [&](double turn) {  // the wall x = truth.x + front + 0.07 (world = base before the turn)
    std::vector<Vec2> w;
    const Pose2 base{0.0, 0.0, turn};
    for (double y = -1.5; y <= 1.5; y += 0.02) w.push_back(base.inverseTransform({truth.x + front + 0.07, y}));
    return w;
  };
  std::vector<Vec2> before = rails, after;
  for (size_t k = 0; k < rails.size(); ++k)  // the second scan's range noise, up to 1.4 cm
    after.push_back(rails[k] + 0.01 * Vec2(std::sin(1.7 * k), std::cos(2.3 * k)));
  for (const Vec2& q : wallSeen(0.0)) before.push_back(q);
  for (const Vec2& q : wallSeen(15.0 * M_PI / 180)) after.push_back(q);
  // One scan alone: the fit takes the wall for the load's front and moves the load into it.
  const Pose2 one = fitHeldLoad(before, truth, 0.2, 12.0 * M_PI / 180, 15, outline);
  EXPECT_GT(one.x - truth.x, 0.03) << "the single-scan fit no longer reaches the wall: the test shows nothing";
  // What stayed put across the turn: the rails, and of the wall only what
  // lies where the two lines cross (within 3 cm of a line crossing at 15°:
  // 0.03 / sin 15° = 12 cm either side, a dozen returns 2 cm apart).
  const std::vector<Vec2> own = persistentReturns(before, after, 0.03);
  EXPECT_GE(own.size(), rails.size());
  EXPECT_LE(own.size(), rails.size() + 12);
  const Pose2 kept = fitHeldLoad(own, truth, 0.2, 12.0 * M_PI / 180, 15, outline);
  EXPECT_LT((kept.position() - truth.position()).norm(), 0.01);
  // And an estimate 5 cm and 3° off is still pulled back to the rails.
  const Pose2 off{truth.x - 0.03, truth.y + 0.04, 3.0 * M_PI / 180};
  const Pose2 back_on = fitHeldLoad(own, off, 0.2, 12.0 * M_PI / 180, 15, outline);
  EXPECT_LT((back_on.position() - truth.position()).norm(), 0.025);
  EXPECT_LT(std::abs(wrapAngle(back_on.yaw - truth.yaw)), 1.5 * M_PI / 180);
  int inside = 0;  // every rail return of the second scan is the load's again
  for (size_t k = 0; k < rails.size(); ++k) inside += pointInPolygon(outline(back_on), after[k]);
  EXPECT_EQ(inside, static_cast<int>(rails.size()));
  int off_inside = 0;  // which the estimate was not
  for (size_t k = 0; k < rails.size(); ++k) off_inside += pointInPolygon(outline(off), after[k]);
  EXPECT_LT(off_inside, static_cast<int>(rails.size()));
  // Straight back along the way instead of a turn: the wall across stays
  // out of the persistent set too (it moved 0.3 m in the base frame).
  std::vector<Vec2> reversed = rails;
  for (const Vec2& q : wallSeen(0.0)) reversed.push_back(q + Vec2(0.3, 0.0));
  EXPECT_EQ(persistentReturns(before, reversed, 0.03).size(), rails.size());
}

}  // namespace
}  // namespace trolleybot::nodes
