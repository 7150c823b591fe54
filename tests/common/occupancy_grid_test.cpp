#include "common/occupancy_grid.h"

#include <gtest/gtest.h>

#include <cmath>

namespace trolleybot {
namespace {

OccupancyGrid2D grid(const Vec2& origin, int w, int h, Cell fill) {
  OccupancyGrid2D g;
  g.origin = origin;
  g.resolution = 1.0;
  g.width = w;
  g.height = h;
  g.cells.assign(static_cast<size_t>(w) * h, fill);
  return g;
}

TEST(OccupancyGrid, AgreementCountsOnlyCellsBothKnowAcrossOrigins) {
  OccupancyGrid2D a = grid({0, 0}, 4, 1, Cell::kFree);
  a.cells[3] = Cell::kUnknown;
  // b starts one cell to the right: a's cells 1 and 2 fall on b's 0 and 1; a's cell 0 is outside b.
  OccupancyGrid2D b = grid({1, 0}, 3, 1, Cell::kFree);
  b.cells[1] = Cell::kOccupied;
  int64_t both = -1;
  EXPECT_DOUBLE_EQ(agreementOnKnown(a, b, &both), 0.5);  // cell 1 agrees, cell 2 does not
  EXPECT_EQ(both, 2);
  EXPECT_DOUBLE_EQ(agreementOnKnown(a, grid({10, 10}, 2, 2, Cell::kFree), &both), 0.0);
  EXPECT_EQ(both, 0);
}

TEST(OccupancyGrid, LineOfSightIsBlockedOnlyByOccupiedCells) {
  OccupancyGrid2D g;
  g.resolution = 0.1;
  g.width = 50;
  g.height = 20;
  g.cells.assign(1000, Cell::kFree);
  for (int y = 0; y < 15; ++y) g.cells[static_cast<size_t>(y) * 50 + 25] = Cell::kOccupied;  // a wall at x 2.5-2.6
  g.cells[static_cast<size_t>(17) * 50 + 10] = Cell::kUnknown;
  EXPECT_FALSE(lineOfSight(g, {1.0, 0.5}, {4.0, 0.5}));
  EXPECT_FALSE(lineOfSight(g, {1.0, 0.5}, {4.0, 1.4}));   // across it at a slant
  EXPECT_TRUE(lineOfSight(g, {1.0, 1.75}, {4.0, 1.75}));  // over its end, through an unknown cell
  EXPECT_TRUE(lineOfSight(g, {1.0, 0.5}, {2.4, 0.5}));    // up to it
  EXPECT_TRUE(lineOfSight(g, {-3.0, 0.5}, {-1.0, 0.5}));  // outside the grid
  EXPECT_FALSE(lineOfSight(g, {std::nan(""), 0.5}, {1.0, 0.5}));
}

}  // namespace
}  // namespace trolleybot
