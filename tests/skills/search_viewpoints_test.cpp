// skills::searchViewpoints on hand-made grids: one open room needs one
// viewpoint, two rooms joined by a door one each, and what the map does not
// know blocks the view like a wall.

#include "skills/search_viewpoints.h"

#include <gtest/gtest.h>

namespace trolleybot::skills {
namespace {

/// A grid of `w` x `h` m at 0.1 m, free inside a 0.2 m wall all round.
OccupancyGrid2D room(double w, double h) {
  OccupancyGrid2D g;
  g.resolution = 0.1;
  g.width = static_cast<int>(std::lround(w / g.resolution));
  g.height = static_cast<int>(std::lround(h / g.resolution));
  g.cells.assign(static_cast<size_t>(g.width) * g.height, Cell::kFree);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (x < 2 || y < 2 || x >= g.width - 2 || y >= g.height - 2)
        g.cells[static_cast<size_t>(y) * g.width + x] = Cell::kOccupied;
  return g;
}

/// Cells of column band [x0, x1) (metres) set to `c`, but for a gap [y0, y1).
void wallAt(OccupancyGrid2D* g, double x0, double x1, Cell c, double gap0 = 0.0, double gap1 = 0.0) {
  for (int y = 0; y < g->height; ++y)
    for (int x = 0; x < g->width; ++x) {
      const Vec2 p = g->center(x, y);
      if (p.x() >= x0 && p.x() < x1 && !(p.y() >= gap0 && p.y() < gap1))
        g->cells[static_cast<size_t>(y) * g->width + x] = c;
    }
}

TEST(SearchViewpoints, OneOpenRoomWithinRangeNeedsOne) {
  const OccupancyGrid2D g = room(6.0, 5.0);
  const std::vector<Vec2> v = searchViewpoints(g, {}, SearchViewpointOptions{});
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(g.at(v[0]), Cell::kFree);
}

TEST(SearchViewpoints, TwoRoomsJoinedByADoorNeedOneEachAndStandWithRoomAround) {
  OccupancyGrid2D g = room(16.0, 5.0);
  wallAt(&g, 8.0, 8.2, Cell::kOccupied, 2.0, 3.0);  // a 1 m door
  SearchViewpointOptions o;
  const std::vector<Vec2> v = searchViewpoints(g, {}, o);
  ASSERT_GE(v.size(), 2u);
  int west = 0, east = 0;
  for (const Vec2& p : v) {
    west += p.x() < 8.0;
    east += p.x() > 8.2;
    // Free all round to the clearance.
    for (double a = 0.0; a < 2 * M_PI; a += 0.3)
      EXPECT_EQ(g.at(p + (o.clearance - 0.1) * Vec2(std::cos(a), std::sin(a))), Cell::kFree) << p.transpose();
  }
  EXPECT_GE(west, 1);
  EXPECT_GE(east, 1);
  // Only inside the area asked: the west room alone.
  const std::vector<Vec2> w = searchViewpoints(g, rectanglePolygon({0.0, 0.0}, {8.0, 5.0}), o);
  ASSERT_FALSE(w.empty());
  for (const Vec2& p : w) EXPECT_LT(p.x(), 8.0);
}

// Only the places `look_for` marks need seeing: the east room of two, from
// viewpoints in it or at its door; none when nothing is marked. Viewpoints
// may stand anywhere free.
TEST(SearchViewpoints, OnlyThePlacesAskedForNeedSeeing) {
  OccupancyGrid2D g = room(16.0, 5.0);
  wallAt(&g, 8.0, 8.2, Cell::kOccupied, 2.0, 3.0);  // a 1 m door
  std::vector<uint8_t> east(g.cells.size(), 0);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) east[static_cast<size_t>(y) * g.width + x] = g.center(x, y).x() > 8.2;
  const std::vector<Vec2> all = searchViewpoints(g, {}, SearchViewpointOptions{});
  const std::vector<Vec2> v = searchViewpoints(g, {}, SearchViewpointOptions{}, nullptr, east);
  ASSERT_FALSE(v.empty());
  EXPECT_LT(v.size(), all.size());
  for (const Vec2& p : v) EXPECT_GT(p.x(), 7.0) << "sees into the east room: " << p.transpose();
  EXPECT_TRUE(
      searchViewpoints(g, {}, SearchViewpointOptions{}, nullptr, std::vector<uint8_t>(g.cells.size(), 0)).empty());
  // A strip narrower than the lattice (0.2 m along the north wall, no
  // lattice point in it) is still looked at.
  std::vector<uint8_t> strip(g.cells.size(), 0);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) strip[static_cast<size_t>(y) * g.width + x] = g.center(x, y).y() > 4.6;
  EXPECT_FALSE(searchViewpoints(g, {}, SearchViewpointOptions{}, nullptr, strip).empty());
  // Stray cells (one in each lattice square of the east room) are no
  // floor a trolley could stand on unseen.
  std::vector<uint8_t> stray(g.cells.size(), 0);
  for (int y = 7; y < g.height; y += 10)
    for (int x = 87; x < g.width - 2; x += 10) stray[static_cast<size_t>(y) * g.width + x] = 1;
  EXPECT_TRUE(searchViewpoints(g, {}, SearchViewpointOptions{}, nullptr, stray).empty());
  // A mask of another size is no mask of this grid.
  EXPECT_THROW(searchViewpoints(g, {}, SearchViewpointOptions{}, nullptr, std::vector<uint8_t>(3, 1)),
               std::invalid_argument);
}

TEST(SearchViewpoints, WhatTheMapDoesNotKnowBlocksTheView) {
  OccupancyGrid2D g = room(6.0, 5.0);
  wallAt(&g, 2.9, 3.1, Cell::kUnknown, 4.4, 5.0);  // an unknown strip with a gap at the top
  const std::vector<Vec2> v = searchViewpoints(g, {}, SearchViewpointOptions{});
  EXPECT_GE(v.size(), 2u);
  // So does distance: a 40 m hall needs at least three (each sees 12 m of
  // it), and no more than one per range of its length.
  const OccupancyGrid2D hall = room(40.0, 4.0);
  const std::vector<Vec2> h = searchViewpoints(hall, {}, SearchViewpointOptions{});
  EXPECT_GE(h.size(), 3u);
  EXPECT_LE(h.size(), 6u);
}

}  // namespace
}  // namespace trolleybot::skills
