#include "hw/sim/coverage.h"

#include <gtest/gtest.h>

#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

TEST(Coverage, ReachableAreaIsTheRoomsFloor) {
  const World w = testing::boxRoom(8.0, 6.0);
  const CoverageTracker cov(w, 0.1);
  // Inner floor: (8 - 0.2) x (6 - 0.2) m, up to rasterisation of the wall edges.
  EXPECT_NEAR(cov.reachableArea(), 7.8 * 5.8, 0.6);
  EXPECT_DOUBLE_EQ(cov.fraction(), 0.0);
}

TEST(Coverage, WallsBlockTheView) {
  World w = testing::boxRoom(12.0, 6.0);
  // A closed partition at x = 6 with one door: from the left room, the right
  // room is seen only through the door.
  w.solids.push_back(Prism::wall({6.0, 0.0}, {6.0, 2.5}, 0.2));
  w.solids.push_back(Prism::wall({6.0, 3.5}, {6.0, 6.0}, 0.2));
  w.start = {1.0, 1.0, 0.0};
  CoverageTracker cov(w, 0.1);
  RayCaster rc(w);
  cov.observe(rc, {2.0, 1.0}, 1.0, 10.0, 1024, 0.0);
  const FloorGrid& g = cov.grid();
  EXPECT_TRUE(cov.seen()[g.cellIndex({4.0, 4.0})]);   // same room
  EXPECT_FALSE(cov.seen()[g.cellIndex({9.0, 1.0})]);  // behind the partition
  EXPECT_LT(cov.fraction(), 0.7);
  EXPECT_GT(cov.fraction(), 0.4);
}

TEST(Coverage, MonotoneAndNearlyCompleteOnAFullSweepOfASmallWorld) {
  const World w = loadWorld("gen:office?seed=2&trolleys=2");
  SimOptions o;
  Simulator sim(w, o, 1);
  const SweepResult r = runCoverageSweep(sim, 900.0, 0.995);
  const auto& series = sim.coverage().series();
  ASSERT_GT(series.size(), 10u);
  for (size_t i = 1; i < series.size(); ++i) {
    EXPECT_GE(series[i].second, series[i - 1].second);
    EXPECT_GT(series[i].first, series[i - 1].first);
  }
  EXPECT_GE(r.coverage, 0.98);
  EXPECT_EQ(r.collisions, 0);
}

// sim.coverage_range: floor counts as covered only within that range of the
// LiDAR (eval layout's sweep for the object search's frontiers). The first
// scan covers only the floor within 2 m; a sweep with it still covers the
// room, on a longer route than the sweep of the LiDAR's whole reach.
TEST(Coverage, ACoverageRangeCountsOnlyTheFloorWithinIt) {
  World w = testing::boxRoom(12.0, 6.0);
  w.start = {2.0, 3.0, 0.0};
  SimOptions o;
  o.coverage_range = 2.0;
  Simulator near(w, o, 1), far(w, SimOptions{}, 1);
  near.step();
  far.step();
  ASSERT_GT(near.coverage().fraction(), 0.0);
  const FloorGrid& g = near.coverage().grid();
  const Vec2 lidar = near.pose().transform({RobotModel{}.lidar.x, 0.0});
  for (int k = 0; k < static_cast<int>(g.size()); ++k)
    if (near.coverage().seen()[k]) {
      EXPECT_LE((g.cellCenter(k) - lidar).norm(), 2.0 + g.resolution());
    }
  EXPECT_GT(far.coverage().fraction(), 2.0 * near.coverage().fraction());
  const SweepResult rn = runCoverageSweep(near, 900.0, 0.95), rf = runCoverageSweep(far, 900.0, 0.95);
  EXPECT_TRUE(rn.reached_target) << rn.coverage;
  EXPECT_TRUE(rf.reached_target) << rf.coverage;
  EXPECT_GT(rn.time, rf.time);
  EXPECT_EQ(rn.collisions, 0);
}

}  // namespace
}  // namespace trolleybot::hw::sim
