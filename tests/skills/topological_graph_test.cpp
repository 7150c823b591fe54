#include "skills/planning/topological_graph.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/errors.h"
#include "tests/skills/grid_scenes.h"

namespace trolleybot::skills {
namespace {

Polygon2 box(double x0, double y0, double x1, double y1) { return rectanglePolygon({x0, y0}, {x1, y1}); }

/// Two 6 x 6 m rooms side by side, joined by a 1.2 m door in the wall x = 6.
std::vector<Polygon2> twoRooms() {
  return {box(-0.1, -0.1, 12.1, 0.0), box(-0.1, 6.0, 12.1, 6.1), box(-0.1, 0.0, 0.0, 6.0),
          box(12.0, 0.0, 12.1, 6.0),  box(5.95, 0.0, 6.05, 2.4), box(5.95, 3.6, 6.05, 6.0)};
}

TEST(TopologicalGraph, ANodeInsideAnObstacleMovesPerpendicularToItsNearestEdge) {
  // A 2 x 4 m block; a point 0.3 m inside its left edge.
  const TopologicalGraph g({box(4, 2, 6, 6)}, {0, 0}, {10, 8});
  const auto p = g.pushOut({4.3, 4.0});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->y(), 4.0, 1e-9);  // perpendicular to the edge x = 4
  EXPECT_NEAR(p->x(), 4.0 - g.options().clearance, 1e-5);
  EXPECT_GE(g.clearance(*p), g.options().clearance - 1e-6);
  // Outside but too near the top edge: pushed straight up to the clearance.
  const auto q = g.pushOut({5.0, 6.1});
  ASSERT_TRUE(q.has_value());
  EXPECT_NEAR(q->x(), 5.0, 1e-9);
  EXPECT_NEAR(q->y(), 6.0 + g.options().clearance, 1e-5);
  // Already clear: unchanged.
  const auto r = g.pushOut({1.0, 1.0});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(*r, Vec2(1.0, 1.0));
}

TEST(TopologicalGraph, ANodeInAGapNarrowerThanTwiceTheClearanceIsDropped) {
  // Two blocks 0.5 m apart: no point between them has 0.4 m clearance.
  const TopologicalGraph g({box(0, 0, 4, 4), box(4.5, 0, 8.5, 4)}, {-2, -2}, {10, 6});
  EXPECT_FALSE(g.pushOut({4.25, 2.0}).has_value());
  for (const auto& n : g.nodes()) EXPECT_GE(g.clearance(n.position), g.options().clearance - 1e-6);
}

TEST(TopologicalGraph, EveryNodeAndEdgeKeepsTheClearance) {
  // The lattice (every metre from -0.5 + 0.5) puts nodes on the walls.
  const TopologicalGraph g(twoRooms(), {-0.5, -0.5}, {12.5, 6.5});
  ASSERT_GT(g.nodes().size(), 40u);
  int pushed = 0, edges = 0;
  for (size_t i = 0; i < g.nodes().size(); ++i) {
    EXPECT_GE(g.clearance(g.nodes()[i].position), g.options().clearance - 1e-6);
    pushed += g.nodes()[i].pushed;
    for (const auto& [j, len] : g.edges()[i]) {
      ++edges;
      // Sampled along the edge: nowhere nearer an obstacle than the clearance.
      const Vec2 a = g.nodes()[i].position, b = g.nodes()[j].position;
      for (double t = 0; t <= 1.0; t += 0.05) EXPECT_GE(g.clearance(a + t * (b - a)), g.options().clearance - 1e-6);
      EXPECT_NEAR(len, (b - a).norm(), 1e-9);
    }
  }
  EXPECT_GT(pushed, 0);  // the lattice's nodes next to walls were moved, not dropped
  EXPECT_GT(edges, 100);
}

TEST(TopologicalGraph, TheRouteBetweenRoomsGoesThroughTheDoor) {
  const TopologicalGraph g(twoRooms(), {0, 0}, {12, 6});
  // The straight line crosses the wall at y = 1.25.
  const std::vector<Vec2> route = g.route({2.0, 1.0}, {10.0, 1.5});
  ASSERT_GE(route.size(), 3u);
  EXPECT_EQ(route.front(), Vec2(2.0, 1.0));
  EXPECT_EQ(route.back(), Vec2(10.0, 1.5));
  bool through_door = false;
  for (size_t i = 0; i + 1 < route.size(); ++i) {
    EXPECT_TRUE(g.visible(route[i], route[i + 1]));
    const Vec2 a = route[i], b = route[i + 1];
    if ((a.x() - 6.0) * (b.x() - 6.0) <= 0.0) {  // the leg that crosses x = 6
      const double y = a.y() + (b.y() - a.y()) * (6.0 - a.x()) / (b.x() - a.x());
      through_door = y > 2.4 + 0.39 && y < 3.6 - 0.39;
    }
  }
  EXPECT_TRUE(through_door);
  // Line-of-sight shortening leaves few waypoints (start, door side(s), goal).
  EXPECT_LE(route.size(), 5u);
}

TEST(TopologicalGraph, NoRouteToAClosedRoomAndInvalidOptionsAreRejected) {
  std::vector<Polygon2> walls = twoRooms();
  walls.push_back(box(5.95, 2.4, 6.05, 3.6));  // the door shut
  const TopologicalGraph g(walls, {0, 0}, {12, 6});
  EXPECT_TRUE(g.route({2.0, 1.0}, {10.0, 5.0}).empty());
  TopologicalGraphOptions bad;
  bad.connect_radius = 0.5;  // below the spacing: no edges possible
  EXPECT_THROW(TopologicalGraph(walls, {0, 0}, {12, 6}, bad), InputError);
  EXPECT_THROW(TopologicalGraph(walls, {0, 0}, {0, 6}), InputError);
}

TEST(SegmentedPlanning, SearchesEachLegOfTheRouteAndJoinsThem) {
  // The same two rooms as a 0.05 m grid for Hybrid A*.
  std::vector<std::pair<Vec2, Vec2>> rects;
  for (const auto& p : twoRooms()) rects.push_back({p[0].cwiseMin(p[2]), p[0].cwiseMax(p[2])});
  OccupancyGrid2D grid = testing::scene(12.2, 6.2, 0.05, {});
  grid.origin = {-0.1, -0.1};
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      for (const auto& [lo, hi] : rects) {
        const Vec2 c = grid.center(x, y);
        if (c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y())
          grid.cells[static_cast<size_t>(y) * grid.width + x] = Cell::kOccupied;
      }
  const HybridAStar planner(grid, VehicleGeometry{});
  const TopologicalGraph graph(twoRooms(), {0, 0}, {12, 6});
  const SegmentedPlan far = planSegmented(planner, graph, {1.5, 1.5, 0.0}, {10.5, 1.5, -M_PI / 2});
  ASSERT_TRUE(far.plan.found()) << far.plan.reason;
  EXPECT_FALSE(far.fell_back_direct);
  EXPECT_GE(far.segments, 2);
  EXPECT_GE(far.plan.min_clearance, 0.10 - 1e-6);
  EXPECT_LT((far.plan.path.back().pose.position() - Vec2(10.5, 1.5)).norm(), 1e-6);
  EXPECT_LT((far.plan.path.front().pose.position() - Vec2(1.5, 1.5)).norm(), 1e-6);
  // The joined path is continuous: no jump between consecutive poses.
  for (size_t i = 1; i < far.plan.path.size(); ++i)
    EXPECT_LT((far.plan.path[i].pose.position() - far.plan.path[i - 1].pose.position()).norm(), 0.2);
  for (const auto& q : far.plan.path) EXPECT_GE(planner.footprintClearance(q.pose), 0.10 - 1e-6);
  // A near goal in sight: searched directly, no graph.
  const SegmentedPlan near = planSegmented(planner, graph, {1.5, 1.5, 0.0}, {4.0, 2.0, 0.0});
  ASSERT_TRUE(near.plan.found());
  EXPECT_TRUE(near.waypoints.empty());
  EXPECT_EQ(near.segments, 1);
}

}  // namespace
}  // namespace trolleybot::skills
