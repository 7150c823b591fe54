// Hybrid A* on analytic scenes: a corridor, a U-turn, a door just wider than
// the robot, an unreachable goal, a goal inside an obstacle; the distance
// field against brute force; the footprint's covering circles.

#include "skills/planning/hybrid_astar.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/errors.h"
#include "grid_scenes.h"

namespace trolleybot::skills {
namespace {

using testing::scene;

/// Every path pose keeps the margin, every step is a drivable arc.
void expectDrivable(const HybridAStar& planner, const PlanResult& r, const VehicleGeometry& v, double margin) {
  ASSERT_TRUE(r.found()) << toString(r.status) << ": " << r.reason;
  EXPECT_GE(r.min_clearance, margin - 1e-9);
  // Paths keep to 85 % of the steering limit (HybridAStarOptions::steer_fraction).
  const double kmax = std::tan(0.85 * v.max_steer) / v.wheelbase;
  for (size_t i = 1; i < r.path.size(); ++i) {
    const Pose2& a = r.path[i - 1].pose;
    const Pose2& b = r.path[i].pose;
    const double ds = (b.position() - a.position()).norm();
    ASSERT_LT(ds, 0.2) << "a jump at " << i;
    EXPECT_GE(planner.footprintClearance(b), margin - 1e-9) << i;
    // At a cusp (the direction changes) the chord between two samples is not
    // the arc driven: skip those steps.
    if (ds > 1e-4 && r.path[i].reverse == r.path[i - 1].reverse &&
        (i < 2 || r.path[i - 1].reverse == r.path[i - 2].reverse)) {
      const double dyaw = std::abs(std::atan2(std::sin(b.yaw - a.yaw), std::cos(b.yaw - a.yaw)));
      EXPECT_LE(dyaw / ds, kmax * 1.02 + 1e-6)
          << "curvature beyond 1/R_min at " << i << " of " << r.path.size() << " reverse " << r.path[i].reverse;
    }
  }
}

TEST(HybridAStar, StraightCorridorIsDrivenStraight) {
  const OccupancyGrid2D g = scene(12, 3, 0.05, {{{0, 0}, {12, 0.3}}, {{0, 2.7}, {12, 3}}});
  const VehicleGeometry v;
  const HybridAStar planner(g, v);
  const PlanResult r = planner.plan({1.5, 1.5, 0.0}, {10.0, 1.5, 0.0});
  expectDrivable(planner, r, v, 0.10);
  EXPECT_NEAR(r.length, 8.5, 0.1);
  EXPECT_TRUE(r.analytic);  // the goal is in sight: the Reeds–Shepp shot takes it
  for (const auto& p : r.path) EXPECT_FALSE(p.reverse);
}

TEST(HybridAStar, UTurnInADeadEndNeedsReverseOrAWideTurn) {
  // A 2.2 m wide dead-end corridor: too narrow to turn in one go (the paths'
  // turning radius is about 1.4 m), so the robot must reverse at least once.
  const OccupancyGrid2D g = scene(10, 2.8, 0.05, {{{0, 0}, {10, 0.3}}, {{0, 2.5}, {10, 2.8}}, {{9.7, 0}, {10, 2.8}}});
  const VehicleGeometry v;
  const HybridAStar planner(g, v);
  const PlanResult r = planner.plan({5.0, 1.4, 0.0}, {5.0, 1.4, M_PI});
  expectDrivable(planner, r, v, 0.10);
  bool reversed = false;
  for (const auto& p : r.path) reversed |= p.reverse;
  EXPECT_TRUE(reversed);
  // Without reverse there is no way to turn around in that corridor.
  HybridAStarOptions forward_only;
  forward_only.allow_reverse = false;
  forward_only.max_expansions = 20000;
  const PlanResult f = HybridAStar(g, v, forward_only).plan({5.0, 1.4, 0.0}, {5.0, 1.4, M_PI});
  EXPECT_FALSE(f.found());
}

TEST(HybridAStar, PassesADoorJustWiderThanTheFootprintPlusMargin) {
  // A wall at x = 5 with a door; the robot is 0.6 m wide, the margin 0.1 m.
  const double res = 0.05;
  for (double door : {1.0, 0.7}) {
    const double lo = 2.5 - door / 2, hi = 2.5 + door / 2;
    const OccupancyGrid2D g = scene(10, 5, res, {{{4.9, 0}, {5.1, lo}}, {{4.9, hi}, {5.1, 5}}});
    const VehicleGeometry v;
    const HybridAStar planner(g, v);
    const PlanResult r = planner.plan({2.0, 2.5, 0.0}, {8.0, 2.5, 0.0});
    if (door == 1.0) {
      expectDrivable(planner, r, v, 0.10);
    } else {
      // 0.7 m: narrower than 0.6 m + 2 x 0.1 m.
      EXPECT_EQ(r.status, PlanResult::Status::kNoPath) << r.reason;
      EXPECT_FALSE(r.reason.empty());
    }
  }
}

TEST(HybridAStar, ASlitNoBodyPassesDoesNotDrawTheSearch) {
  // A wall across a 30 m x 24 m hall with a 0.45 m slit on the straight
  // line from start to goal and a 1.5 m door 16 m off it. The 2D heuristic's
  // mask must not let the axle through the slit (with the margin it needs
  // 0.35 m from anything): when it did, the search filled the hall before
  // the wall with states the slit's short way rated cheap (a terminal map
  // ran out of its 200000 expansions so).
  const OccupancyGrid2D g =
      scene(30, 24, 0.05, {{{14.9, 0}, {15.1, 1.5}}, {{14.9, 3.0}, {15.1, 17.775}}, {{14.9, 18.225}, {15.1, 24}}});
  const VehicleGeometry v;
  const HybridAStar planner(g, v);
  const PlanResult r = planner.plan({12.0, 18.0, 0.0}, {18.0, 18.0, 0.0});
  expectDrivable(planner, r, v, 0.10);
  EXPECT_GT(r.length, 30.0);      // around by the door
  EXPECT_LT(r.expansions, 5000);  // 105 here; 200000 (the budget, no path) with the loose mask
}

TEST(HybridAStar, NoCorridorSaysWhetherTheStartOrTheGoalIsShutIn) {
  // A 3 m x 3 m pocket in a 20 m x 10 m hall, its 0.4 m gap too narrow for
  // the robot (a check-in island whose sides the map leaks through): a goal
  // inside is cut off, a start inside is boxed in. The navigator counts
  // the first against the target and not the second.
  const OccupancyGrid2D g = scene(20, 10, 0.05,
                                  {{{8.5, 3.5}, {11.5, 3.6}},
                                   {{8.5, 6.4}, {11.5, 6.5}},
                                   {{8.5, 3.5}, {8.6, 6.5}},
                                   {{11.4, 3.5}, {11.5, 4.8}},
                                   {{11.4, 5.2}, {11.5, 6.5}}});
  const VehicleGeometry v;
  const HybridAStar planner(g, v);
  const PlanResult in = planner.plan({3.0, 5.0, 0.0}, {10.0, 5.0, 0.0});
  EXPECT_EQ(in.status, PlanResult::Status::kNoPath) << in.reason;
  EXPECT_FALSE(in.start_boxed_in);
  const PlanResult out = planner.plan({10.0, 5.0, 0.0}, {3.0, 5.0, 0.0});
  EXPECT_EQ(out.status, PlanResult::Status::kNoPath) << out.reason;
  EXPECT_TRUE(out.start_boxed_in);
}

TEST(HybridAStar, UnreachableAndBlockedGoalsHaveAStatusNotAThrow) {
  const OccupancyGrid2D g = scene(10, 5, 0.05, {{{4.9, 0}, {5.1, 5}}});  // a wall across
  const VehicleGeometry v;
  const HybridAStar planner(g, v);
  const PlanResult unreachable = planner.plan({2.0, 2.5, 0.0}, {8.0, 2.5, 0.0});
  EXPECT_EQ(unreachable.status, PlanResult::Status::kNoPath);
  const PlanResult inside = planner.plan({2.0, 2.5, 0.0}, {5.0, 2.5, 0.0});
  EXPECT_EQ(inside.status, PlanResult::Status::kGoalBlocked);
  EXPECT_NE(inside.reason.find("goal"), std::string::npos);
  const PlanResult start = planner.plan({5.0, 2.5, 0.0}, {2.0, 2.5, 0.0});
  EXPECT_EQ(start.status, PlanResult::Status::kStartBlocked);
  const PlanResult off_map = planner.plan({2.0, 2.5, 0.0}, {50.0, 2.5, 0.0});
  EXPECT_EQ(off_map.status, PlanResult::Status::kGoalBlocked);
  EXPECT_NE(off_map.reason.find("outside the map"), std::string::npos) << off_map.reason;
  const PlanResult nan = planner.plan({std::nan(""), 2.5, 0.0}, {2.0, 2.5, 0.0});
  EXPECT_FALSE(nan.found());
  // A tiny budget ends with its own status.
  HybridAStarOptions tiny;
  tiny.max_expansions = 3;
  tiny.analytic_every = 1000;
  const OccupancyGrid2D open = scene(20, 20, 0.1, {{{9.5, 0}, {10.5, 15}}});
  const PlanResult b = HybridAStar(open, v, tiny).plan({2, 2, 0}, {18, 2, 0});
  EXPECT_EQ(b.status, PlanResult::Status::kBudgetExhausted);
  EXPECT_EQ(b.expansions, 3);
}

TEST(HybridAStar, EscapesAStartWhoseCirclesBulgeIntoAChair) {
  // The bumper 5 cm short of a chair: the covering circles (0.2 m past the
  // bumper) overlap it, the body does not. Without escape the start is
  // blocked; with it the robot backs away and drives round, its body clear
  // all the way and never nearer to anything than at the start.
  const OccupancyGrid2D g = scene(10, 6, 0.05, {{{4.0, 2.8}, {4.2, 3.2}}});
  const VehicleGeometry v;
  const Pose2 start{3.0, 3.0, 0.0}, goal{7.5, 3.0, 0.0};
  const HybridAStar strict(g, v);
  EXPECT_LT(strict.footprintClearance(start), 0.0);
  EXPECT_GT(strict.bodyClearance(start), 0.03);
  EXPECT_EQ(strict.plan(start, goal).status, PlanResult::Status::kStartBlocked);
  HybridAStarOptions o;
  o.escape_blocked_start = true;
  const HybridAStar escape(g, v, o);
  const PlanResult r = escape.plan(start, goal);
  ASSERT_TRUE(r.found()) << toString(r.status) << ": " << r.reason;
  for (const auto& p : r.path) {
    EXPECT_GE(escape.bodyClearance(p.pose), o.escape_margin - 1e-9);
    EXPECT_GE(escape.footprintClearance(p.pose), escape.footprintClearance(start) - 1e-6);
  }
  EXPECT_TRUE(r.path.front().reverse || r.path[1].reverse) << "it must back away from the chair first";
  // Backed (here: driven) right up to it, the bumper within 2 cm: the body's
  // own clearance is the floor, and the way out never comes nearer.
  const Pose2 touching{3.04, 3.0, 0.0};
  const double body = escape.bodyClearance(touching);
  EXPECT_LT(body, o.escape_margin);
  EXPECT_GE(body, -0.025);
  const PlanResult out = escape.plan(touching, goal);
  ASSERT_TRUE(out.found()) << toString(out.status) << ": " << out.reason;
  for (const auto& p : out.path) EXPECT_GE(escape.bodyClearance(p.pose), body - 1e-6);
  // A body really overlapping the chair is still blocked.
  EXPECT_EQ(escape.plan({3.2, 3.0, 0.0}, goal).status, PlanResult::Status::kStartBlocked);
  // Escape leaves a free start alone: the same path as without it.
  const PlanResult a = strict.plan({1.0, 1.0, 0.0}, goal), b = escape.plan({1.0, 1.0, 0.0}, goal);
  ASSERT_TRUE(a.found() && b.found());
  EXPECT_EQ(a.path.size(), b.path.size());
}

TEST(HybridAStar, BacksOutOfABayNarrowerThanTheMarginWants) {
  // Nose first in a bay 2 cm wider than the body on either side: the
  // circles (1.5 cm past the sides) overlap its walls, and nowhere in the bay
  // does the axle have the 0.35 m the full margin's 2D mask wants. Escaping,
  // the bay's cells within escape_radius are opened for the heuristic;
  // before, the start's own cell was cut off and the plan ended "no
  // corridor" (terminal seed 2, a return holding a trolley from a side room).
  const OccupancyGrid2D g =
      scene(10, 6, 0.01, {{{6.6, 2.39}, {8.0, 2.69}}, {{6.6, 3.31}, {8.0, 3.61}}, {{8.0, 2.39}, {8.2, 3.61}}});
  const VehicleGeometry v;
  const Pose2 start{8.0 - 0.02 - v.front_overhang, 3.0, 0.0}, goal{2.0, 3.0, 0.0};
  HybridAStarOptions o;
  o.escape_blocked_start = true;
  const HybridAStar escape(g, v, o);
  ASSERT_LT(escape.footprintClearance(start), 0.0);
  ASSERT_GT(escape.bodyClearance(start), 0.005);
  const PlanResult r = escape.plan(start, goal);
  ASSERT_TRUE(r.found()) << toString(r.status) << ": " << r.reason;
  EXPECT_TRUE(r.path.front().reverse || r.path[1].reverse) << "it backs out";
  for (const auto& p : r.path) {
    EXPECT_GE(escape.bodyClearance(p.pose), escape.bodyClearance(start) - 1e-9);
    // Nearer to the walls than the margin only within escape_radius.
    if ((p.pose.position() - start.position()).norm() > o.escape_radius + 1e-9) {
      EXPECT_GE(escape.footprintClearance(p.pose), o.clearance_margin - 1e-9);
    }
  }
  // A bay longer than escape_radius cannot be left that way.
  const OccupancyGrid2D deep =
      scene(10, 6, 0.01, {{{4.6, 2.39}, {8.0, 2.69}}, {{4.6, 3.31}, {8.0, 3.61}}, {{8.0, 2.39}, {8.2, 3.61}}});
  EXPECT_FALSE(HybridAStar(deep, v, o).plan(start, goal).found());
}

TEST(HybridAStar, APositionGoalEndsWithWhicheverHeadingIsCheapest) {
  // A 2.2 m corridor: the goal 6 m ahead faces back the way the robot came.
  // As a pose it needs a turn on the spot (a multi-point manoeuvre); as a
  // position (an exploration goal) the robot just drives there.
  const OccupancyGrid2D g = scene(12, 2.8, 0.05, {{{0, 0}, {12, 0.3}}, {{0, 2.5}, {12, 2.8}}});
  const VehicleGeometry v;
  const HybridAStar planner(g, v);
  const Pose2 start{2.0, 1.4, 0.0}, goal{8.0, 1.4, M_PI};
  const PlanResult pose = planner.plan(start, goal);
  const PlanResult position = planner.plan(start, goal, true);
  expectDrivable(planner, position, v, 0.1);
  ASSERT_TRUE(pose.found()) << pose.reason;
  EXPECT_LT(position.length, pose.length - 2.0);
  EXPECT_LT((position.path.back().pose.position() - goal.position()).norm(), 0.25);
  EXPECT_LT(position.expansions, pose.expansions);
  // Across a 1.4 m corridor no footprint fits: blocked as a pose; as a
  // position another heading fits.
  const Pose2 across{8.0, 1.4, M_PI / 2};
  EXPECT_EQ(planner.plan(start, across).status, PlanResult::Status::kGoalBlocked);
  const PlanResult turned = planner.plan(start, across, true);
  ASSERT_TRUE(turned.found()) << turned.reason;
  EXPECT_LT((turned.path.back().pose.position() - across.position()).norm(), 0.25);
}

TEST(HybridAStar, SamePlanEveryTime) {
  const OccupancyGrid2D g = scene(15, 10, 0.05, {{{5, 0}, {5.3, 7}}, {{10, 3}, {10.3, 10}}});
  const HybridAStar planner(g, VehicleGeometry{});
  const PlanResult a = planner.plan({2, 2, 0}, {13, 8, M_PI / 2}), b = planner.plan({2, 2, 0}, {13, 8, M_PI / 2});
  ASSERT_TRUE(a.found()) << a.reason;
  ASSERT_EQ(a.path.size(), b.path.size());
  for (size_t i = 0; i < a.path.size(); ++i) EXPECT_EQ(a.path[i].pose.x, b.path[i].pose.x);
  EXPECT_EQ(a.expansions, b.expansions);
}

TEST(HybridAStar, BadGridsAndOptionsAreInputErrors) {
  OccupancyGrid2D empty;
  EXPECT_THROW(HybridAStar(empty, VehicleGeometry{}), InputError);
  HybridAStarOptions even;
  even.steer_samples = 4;
  EXPECT_THROW(HybridAStar(scene(5, 5, 0.1, {}), VehicleGeometry{}, even), InputError);
}

TEST(DistanceField, MatchesBruteForceDistances) {
  const OccupancyGrid2D g = scene(6, 4, 0.1, {{{1.0, 1.0}, {1.5, 1.2}}, {{4.0, 2.0}, {4.2, 3.5}}});
  const DistanceField f(g, true);
  for (int y = 0; y < g.height; y += 3)
    for (int x = 0; x < g.width; x += 3) {
      // Brute force: the nearest blocked cell centre, or the border.
      const Vec2 c = g.center(x, y);
      double best =
          std::min({c.x(), c.y(), 6.0 - c.x(), 4.0 - c.y()}) + 0.5 * g.resolution;  // border cells at -0.5 res
      for (int yy = 0; yy < g.height; ++yy)
        for (int xx = 0; xx < g.width; ++xx)
          if (g.cells[static_cast<size_t>(yy) * g.width + xx] == Cell::kOccupied)
            best = std::min(best, (g.center(xx, yy) - c).norm());
      EXPECT_NEAR(f.cellClearance(x, y), std::max(0.0, best - 0.5 * g.resolution), 1e-4) << x << "," << y;
    }
}

TEST(CoveringCircles, CoverTheFootprint) {
  const VehicleGeometry v;
  const CoveringCircles c = CoveringCircles::of(v);
  EXPECT_LE(c.radius, 1.05 * v.width / 2 + 1e-9);
  // Every point of the rectangle is inside some circle.
  for (double x = -v.rear_overhang; x <= v.front_overhang + 1e-9; x += 0.02)
    for (double y = -v.width / 2; y <= v.width / 2 + 1e-9; y += 0.02) {
      bool in = false;
      for (double off : c.offsets) in |= std::hypot(x - off, y) <= c.radius + 1e-9;
      EXPECT_TRUE(in) << x << "," << y;
    }
}

}  // namespace
}  // namespace trolleybot::skills
