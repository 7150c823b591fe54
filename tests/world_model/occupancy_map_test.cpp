// The occupancy layer: segmented simulator scans into OctoMap, projected to
// M_o, frontier cells between free and unknown space.

#include "world_model/occupancy_map.h"

#include <gtest/gtest.h>

#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "test_rooms.h"

namespace trolleybot::world_model {
namespace {

using hw::sim::PointClass;

/// A 12 x 8 m room; with `door`, a wall at x = 6 with a 2 m opening (y 3..5)
/// splits it into two 6 x 8 m rooms.
hw::sim::World rooms(bool door) {
  return testing::walledRoom([door](hw::sim::World& w) {
    if (!door) return;
    w.solids.push_back(hw::sim::Prism::wall({6, 0}, {6, 3}, 0.2));
    w.solids.push_back(hw::sim::Prism::wall({6, 5}, {6, 8}, 0.2));
  });
}

void insertAt(OccupancyMap* map, hw::sim::Simulator* sim, const Pose2& pose) {
  sim->stepTo(pose);
  const Scan& scan = sim->lastScan()->scan;
  ASSERT_TRUE(map->insert(scan, CloudSegmenter(CloudSegmenterOptions{}).segment(scan)));
}

TEST(OccupancyMap, OneScanOfARoomGivesWallsFreeFloorAndNoFrontierInside) {
  hw::sim::World w = rooms(false);
  w.start = {5.7, 4.0, 0.0};  // sensor at (6, 4), the middle of the room
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  OccupancyMap map(OccupancyOptions{});
  const Scan& scan = sim.lastScan()->scan;
  ASSERT_TRUE(map.insert(scan, CloudSegmenter(CloudSegmenterOptions{}).segment(scan)));
  const OccupancyGrid2D g = map.project();
  EXPECT_EQ(g.at({3.0, 4.0}), Cell::kFree);
  EXPECT_EQ(g.at({9.0, 2.0}), Cell::kFree);
  EXPECT_EQ(g.at({6.0, 4.0}), Cell::kFree);  // under the sensor: crossed by the beams to the floor
  EXPECT_EQ(g.at({11.95, 4.0}), Cell::kOccupied);
  EXPECT_EQ(g.at({6.0, 0.05}), Cell::kOccupied);
  EXPECT_EQ(g.at({14.0, 4.0}), Cell::kUnknown);
  // The whole floor inside (11.6 x 7.6 m) is known; walls are a thin ring.
  int free_inside = 0, cells_inside = 0;
  for (double x = 0.3; x < 11.7; x += 0.1)
    for (double y = 0.3; y < 7.7; y += 0.1) {
      ++cells_inside;
      free_inside += g.at({x, y}) == Cell::kFree;
    }
  EXPECT_GT(free_inside, 0.97 * cells_inside);
  // Frontiers only where the room ends (outside the walls), none inside.
  for (const FrontierCluster& f : findFrontiers(g)) {
    const bool inside = f.centroid.x() > 0.5 && f.centroid.x() < 11.5 && f.centroid.y() > 0.5 && f.centroid.y() < 7.5;
    EXPECT_FALSE(inside) << "frontier at " << f.centroid.transpose();
  }
}

TEST(OccupancyMap, TheNextRoomSeenThroughADoorHasFrontiers) {
  hw::sim::Simulator sim(rooms(true), hw::sim::SimOptions{}, 1);
  OccupancyMap map(OccupancyOptions{});
  insertAt(&map, &sim, {3.0, 4.0, 0.0});
  const OccupancyGrid2D one = map.project();
  bool beyond = false;
  for (const FrontierCluster& f : findFrontiers(one)) beyond |= f.centroid.x() > 6.3 && f.centroid.x() < 11.8;
  EXPECT_TRUE(beyond);
  EXPECT_EQ(one.at({9.0, 1.0}), Cell::kUnknown);  // behind the dividing wall
  // Driving into the second room makes it known.
  insertAt(&map, &sim, {8.5, 4.0, 0.0});
  const OccupancyGrid2D two = map.project();
  EXPECT_EQ(two.at({9.0, 1.0}), Cell::kFree);
  EXPECT_GT(two.count(Cell::kFree), one.count(Cell::kFree) + 1000);
  EXPECT_EQ(map.scans(), 2);
  // The incremental projection (after each scan) equals one projection of
  // both scans.
  hw::sim::Simulator sim2(rooms(true), hw::sim::SimOptions{}, 1);
  OccupancyMap once(OccupancyOptions{});
  insertAt(&once, &sim2, {3.0, 4.0, 0.0});
  insertAt(&once, &sim2, {8.5, 4.0, 0.0});
  const OccupancyGrid2D& whole = once.project();
  ASSERT_EQ(whole.width, two.width);
  ASSERT_EQ(whole.height, two.height);
  EXPECT_TRUE(whole.cells == two.cells);
}

TEST(Frontiers, ALongFrontierIsSplitIntoPiecesWithTargetsOnIt) {
  // A free 5.9 x 2.8 m area, walled on three sides, whose right edge
  // (x = 6) borders unknown space: one straight frontier, 2.7 m long.
  OccupancyGrid2D g;
  g.resolution = 0.1;
  g.width = 80;
  g.height = 40;
  g.cells.assign(80 * 40, Cell::kUnknown);
  for (int y = 5; y < 35; ++y)
    for (int x = 0; x < 60; ++x) g.cells[y * 80 + x] = x == 0 || y == 5 || y == 34 ? Cell::kOccupied : Cell::kFree;
  const std::vector<FrontierCluster> clusters = findFrontiers(g);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_NEAR(clusters[0].centroid.x(), 5.95, 1e-9);
  const std::vector<FrontierCluster> pieces = splitFrontiers(clusters, 2.0);
  ASSERT_EQ(pieces.size(), 2u);  // 2.8 m long
  for (const FrontierCluster& p : pieces) {
    EXPECT_NEAR(p.centroid.x(), 5.95, 1e-9);  // on the frontier
    double lo = 1e9, hi = -1e9;
    for (const Vec2& c : p.cells) {
      lo = std::min(lo, c.y());
      hi = std::max(hi, c.y());
    }
    EXPECT_LE(hi - lo, 2.0);
  }
  EXPECT_EQ(splitFrontiers(clusters, 0.5).size(), 6u);
  EXPECT_EQ(splitFrontiers(clusters, 10.0).size(), 1u);
  EXPECT_TRUE(splitFrontiers({}, 2.0).empty());
}

TEST(OccupancyMapBadInput, MismatchedScansAreIgnoredAndOptionsChecked) {
  OccupancyMap map(OccupancyOptions{});
  Scan scan;
  scan.rows = 1;
  scan.cols = 2;
  scan.points.assign(2, Eigen::Vector3f(1, 0, 0));
  scan.range.assign(2, 1.0f);
  SegmentedScan seg;  // no labels
  EXPECT_FALSE(map.insert(scan, seg));
  seg.label.assign(2, SegmentClass::kWall);
  scan.sensor_pose.x = std::nan("");
  EXPECT_FALSE(map.insert(scan, seg));
  EXPECT_EQ(map.scans(), 0);
  EXPECT_EQ(map.project().cells.size(), 0u);
  OccupancyOptions bad;
  bad.band_low = 2.0;
  EXPECT_THROW(OccupancyMap{bad}, InputError);
}

}  // namespace
}  // namespace trolleybot::world_model
