#include "common/occupancy_grid.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace trolleybot
