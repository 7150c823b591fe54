#include "skills/planning/path_smoother.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/errors.h"
#include "skills/planning/hybrid_astar.h"
#include "tests/skills/grid_scenes.h"

namespace trolleybot::skills {
namespace {

/// A 9 m straight path along y = 2 with its interior points wiggling
/// ±4 cm (a path with steering that alternates every point).
std::vector<PathPose> wigglyPath() {
  std::vector<PathPose> p;
  for (int i = 0; i <= 90; ++i) {
    const double x = 1.0 + 0.1 * i;
    const double y = 2.0 + ((i > 3 && i < 87) ? (i % 2 ? 0.04 : -0.04) : 0.0);
    p.push_back({{x, y, 0.0}, false});
  }
  return p;
}

TEST(PathSmoother, StraightensWigglesInFreeSpace) {
  const OccupancyGrid2D grid = testing::scene(12, 4, 0.05, {});
  const HybridAStar planner(grid, VehicleGeometry{});
  std::vector<PathPose> p = wigglyPath();
  const auto clearance = [&](const Pose2& q) { return planner.footprintClearance(q); };
  const double before = maxPathCurvature(p);
  PathSmootherOptions o;
  o.iterations = 200;
  const int changed = smoothPath(&p, clearance, 0.1, 1.0 / planner.turningRadius(), o);
  EXPECT_EQ(changed, 1);
  double worst = 0.0;
  for (const auto& q : p) worst = std::max(worst, std::abs(q.pose.y - 2.0));
  EXPECT_LT(worst, 0.01);                         // from 4 cm
  EXPECT_LT(maxPathCurvature(p), 0.25 * before);  // far straighter
  // The ends keep their poses.
  EXPECT_EQ(p.front().pose.position(), Vec2(1.0, 2.0));
  EXPECT_NEAR(p.back().pose.x, 10.0, 1e-12);
}

TEST(PathSmoother, NeverGivesUpTheMarginOrTheCurvatureBound) {
  // The same wiggles 0.45 m from a wall (the footprint's half width 0.3 m
  // plus a 0.1 m margin leaves 5 cm): what the smoother may do is bounded.
  const OccupancyGrid2D grid = testing::scene(12, 4, 0.05, {{{0, 0}, {12, 1.55}}});
  const HybridAStar planner(grid, VehicleGeometry{});
  std::vector<PathPose> p = wigglyPath();
  const auto clearance = [&](const Pose2& q) { return planner.footprintClearance(q); };
  for (auto& q : p) q.pose.yaw = 0.0;
  const double bound = std::max(maxPathCurvature(p), 1.05 / planner.turningRadius());
  PathSmootherOptions on;
  on.iterations = 200;
  smoothPath(&p, clearance, 0.05, 1.0 / planner.turningRadius(), on);
  EXPECT_LE(maxPathCurvature(p), bound + 1e-9);
  for (size_t i = 2; i + 2 < p.size(); ++i) EXPECT_GE(clearance(p[i].pose), 0.05 - 1e-9) << i;
  PathSmootherOptions bad;
  bad.smooth_weight = 0.9;
  EXPECT_THROW(smoothPath(&p, clearance, 0.05, 1.0, bad), InputError);
}

TEST(PathSmoother, PlannedPathsKeepTheirClearanceAndEnds) {
  // A door just wider than the footprint: the smoothed path still keeps the margin.
  const OccupancyGrid2D grid = testing::scene(12, 6, 0.05, {{{5.9, 0}, {6.1, 2.4}}, {{5.9, 3.4}, {6.1, 6}}});
  HybridAStarOptions ho;
  ho.smoother.iterations = 200;
  const HybridAStar planner(grid, VehicleGeometry{}, ho);
  const PlanResult r = planner.plan({2, 2, 0}, {10, 4, 0});
  ASSERT_TRUE(r.found()) << r.reason;
  EXPECT_GE(r.min_clearance, planner.options().clearance_margin - 1e-9);
  EXPECT_LT((r.path.back().pose.position() - Vec2(10, 4)).norm(), 1e-6);
  EXPECT_LE(maxPathCurvature(r.path), 1.05 / planner.turningRadius() + 1e-6);
}

}  // namespace
}  // namespace trolleybot::skills
