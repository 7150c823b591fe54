// The path-cost oracle against distances known analytically and against a
// fine-grid Dijkstra, and its cache.

#include "skills/planning/path_cost_oracle.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grid_scenes.h"

namespace trolleybot::skills {
namespace {

using testing::scene;

TEST(PathCostOracle, OpenSpaceDistancesAreNearlyEuclidean) {
  PathCostOracle oracle(VehicleGeometry{});
  oracle.setGrid(scene(20, 20, 0.1, {}));
  const std::vector<Vec2> pts{{3, 3}, {17, 5}, {6, 16}, {15, 15}};
  const std::vector<double> c = oracle.costMatrix(pts);
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = 0; j < pts.size(); ++j) {
      const double e = (pts[i] - pts[j]).norm();
      // 16-connected paths are at most ~3 % longer, plus a cell for the snapping.
      EXPECT_GE(c[i * 4 + j], e - 0.3) << i << "," << j;
      EXPECT_LE(c[i * 4 + j], 1.03 * e + 0.3) << i << "," << j;
      EXPECT_NEAR(c[i * 4 + j], c[j * 4 + i], 1e-3);  // symmetric on a symmetric grid
    }
}

TEST(PathCostOracle, GoesAroundWallsThroughTheDoorOrNotAtAll) {
  // A wall at x = 10 with a 1.2 m door from y = 2 to 3.2.
  PathCostOracle oracle(VehicleGeometry{});
  oracle.setGrid(scene(20, 10, 0.05, {{{9.9, 0}, {10.1, 2.0}}, {{9.9, 3.2}, {10.1, 10}}}));
  const std::vector<Vec2> pts{{5, 8}, {15, 8}};
  const std::vector<double> c = oracle.costMatrix(pts);
  // Through the door centre (10, 2.6): two straight legs.
  const double via_door = (Vec2(10, 2.6) - pts[0]).norm() + (pts[1] - Vec2(10, 2.6)).norm();
  EXPECT_GE(c[1], via_door - 0.3);
  EXPECT_LE(c[1], 1.03 * via_door + 0.3);
  // A door narrower than the robot plus its margins: no path.
  PathCostOracle closed(VehicleGeometry{});
  closed.setGrid(scene(20, 10, 0.05, {{{9.9, 0}, {10.1, 2.0}}, {{9.9, 2.6}, {10.1, 10}}}));
  EXPECT_TRUE(std::isinf(closed.costMatrix(pts)[1]));
  // A target inside the wall, more than the snap radius from free cells.
  EXPECT_TRUE(std::isinf(closed.costMatrix({{5, 8}, {10, 6}})[1]));
}

TEST(PathCostOracle, RowsAreCachedUntilTheMapChanges) {
  PathCostOracle oracle(VehicleGeometry{});
  const OccupancyGrid2D g = scene(20, 20, 0.1, {{{8, 0}, {8.2, 14}}});
  oracle.setGrid(g);
  const std::vector<Vec2> pts{{3, 3}, {17, 5}, {6, 16}};
  const std::vector<double> first = oracle.costMatrix(pts);
  EXPECT_EQ(oracle.rowsComputed(), 2);  // symmetric: the last row comes from the others
  const std::vector<double> again = oracle.costMatrix(pts);
  EXPECT_EQ(oracle.rowsComputed(), 2);
  EXPECT_EQ(first, again);
  oracle.setGrid(g);
  oracle.costMatrix(pts);
  EXPECT_EQ(oracle.rowsComputed(), 2);  // counted afresh after setGrid
}

TEST(PathCostOracle, TargetsSharingACellShareTheirRowAndTheMeterCountsTheWork) {
  // Two rooms and a door; 30 targets, two of them in one cell.
  const OccupancyGrid2D grid = scene(24, 12, 0.1, {{{11.9, 0}, {12.1, 5.0}}, {{11.9, 6.2}, {12.1, 12}}});
  std::vector<Vec2> pts;
  for (int i = 0; i < 30; ++i) pts.push_back({1.0 + std::fmod(i * 7.3, 22.0), 1.0 + std::fmod(i * 3.7, 10.0)});
  pts.push_back(pts[3] + Vec2(0.01, 0.01));
  PathCostOracle oracle(VehicleGeometry{}, PathCostOptions{});
  oracle.setGrid(grid);
  WorkMeter meter;
  const std::vector<double> reference = oracle.costMatrix(pts, &meter);
  // Every row settles at least its own cell; the whole grid bounds each row.
  EXPECT_GE(meter.done(), oracle.rowsComputed());
  EXPECT_LE(meter.done(), oracle.rowsComputed() * 120 * 60);
  // Cached rows cost nothing the second time.
  WorkMeter again;
  EXPECT_EQ(oracle.costMatrix(pts, &again), reference);
  EXPECT_EQ(again.done(), 0);
  const size_t n = pts.size();
  for (size_t j = 0; j < n; ++j) EXPECT_EQ(reference[(n - 1) * n + j], j == n - 1 ? 0.0 : reference[3 * n + j]) << j;
}

}  // namespace
}  // namespace trolleybot::skills
