// The 2D occupancy layers against the OctoMap M_o on the same simulator
// scans, and what each layer holds.

#include "world_model/occupancy_layers.h"

#include <gtest/gtest.h>

#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "world_model/occupancy_map.h"

namespace trolleybot::world_model {
namespace {

TEST(OccupancyLayers, AgreeWithTheOctoMapProjectionAndSeparateWallsFromObstacles) {
  // A few scans along the office corridor and into a room (furniture, pillars).
  hw::sim::Simulator sim(hw::sim::loadWorld("gen:office?seed=2&trolleys=0"), hw::sim::SimOptions{}, 1);
  OccupancyMap octo(OccupancyOptions{});
  OccupancyLayers flat(OccupancyOptions{});
  const CloudSegmenter segmenter(CloudSegmenterOptions{});
  const Pose2 start = sim.pose();
  for (double dx : {0.0, 3.0, 6.0, 9.0, 12.0}) {
    ASSERT_TRUE(sim.stepTo({start.x + dx, start.y, 0.0}));
    const Scan& scan = sim.lastScan()->scan;
    const SegmentedScan seg = segmenter.segment(scan);
    ASSERT_TRUE(octo.insert(scan, seg));
    ASSERT_TRUE(flat.insert(scan, seg));
  }
  EXPECT_EQ(flat.scans(), 5);
  const OccupancyGrid2D band = flat.band(), walls = flat.walls();
  int64_t both = 0;
  const double agree = agreementOnKnown(octo.project(), band, &both);
  ASSERT_GT(both, 5000);
  EXPECT_GT(agree, 0.98) << both << " cells known to both";
  // Walls-only occupied cells are band-occupied too; the band has more
  // (furniture, pillars seen from the corridor), and both agree on free.
  int walls_occ = 0, band_occ = 0;
  for (size_t i = 0; i < band.cells.size(); ++i) {
    walls_occ += walls.cells[i] == Cell::kOccupied;
    band_occ += band.cells[i] == Cell::kOccupied;
    if (walls.cells[i] == Cell::kOccupied) {
      EXPECT_EQ(band.cells[i], Cell::kOccupied) << i;
    }
    EXPECT_EQ(walls.cells[i] == Cell::kUnknown, band.cells[i] == Cell::kUnknown) << i;
  }
  EXPECT_GT(walls_occ, 500);
  EXPECT_GT(band_occ, walls_occ);
}

TEST(OccupancyLayers, BadScansAreIgnoredAndOptionsChecked) {
  OccupancyLayers flat(OccupancyOptions{});
  Scan scan;
  scan.points.assign(4, Eigen::Vector3f(1, 0, 0));
  SegmentedScan seg;
  seg.label.assign(3, SegmentClass::kWall);  // one label short
  EXPECT_FALSE(flat.insert(scan, seg));
  seg.label.assign(4, SegmentClass::kWall);
  scan.sensor_pose.x = std::nan("");
  EXPECT_FALSE(flat.insert(scan, seg));
  EXPECT_EQ(flat.scans(), 0);
  EXPECT_EQ(flat.band().cells.size(), 0u);
  OccupancyOptions bad;
  bad.resolution = -1;
  EXPECT_THROW(OccupancyLayers{bad}, InputError);
}

}  // namespace
}  // namespace trolleybot::world_model
