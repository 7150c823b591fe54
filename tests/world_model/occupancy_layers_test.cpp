// The 2D occupancy layers against the OctoMap M_o on the same simulator
// scans, and what each layer holds.

#include "world_model/occupancy_layers.h"

#include <gtest/gtest.h>

#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"
#include "tests/world_model/test_rooms.h"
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

TEST(OccupancyLayers, BeamsPassingOverALowTableDoNotEraseIt) {
  // Office seed 4: along the corridor, through a door and down into a room
  // with a 0.75 m table (1.49 m x 0.65 m at (13.65, 6.04)) 1.1 m inside the
  // door. The LiDAR (1.0 m) sees the table's top and sides; beams that pass
  // over it to the far wall cross its cells in 2D. They must not clear them:
  // a beam above an obstacle's top says nothing about the obstacle (a
  // mission was stopped by the safety check at the table's west end, which
  // the band layer had lost).
  hw::sim::Simulator sim(hw::sim::loadWorld("gen:office?seed=4&trolleys=4"), hw::sim::SimOptions{}, 1);
  OccupancyLayers flat(OccupancyOptions{});
  const CloudSegmenter segmenter(CloudSegmenterOptions{});
  std::vector<Pose2> poses;
  for (double x = 2.0; x <= 13.0; x += 0.1) poses.push_back({x, 9.38, 0.0});
  for (double y = 9.2; y >= 7.4; y -= 0.04) poses.push_back({13.1 - 0.1 * (9.2 - y), y, -1.75});
  for (const Pose2& p : poses) {
    const Scan scan = sim.scanFrom(p).scan;
    ASSERT_TRUE(flat.insert(scan, segmenter.segment(scan)));
  }
  const OccupancyGrid2D band = flat.band();
  // The table's outline, sampled 2 cm inside its edges: every sample's cell occupied.
  const Vec2 c(13.648031548265603, 6.041357339269338),
      half(1.4945272764117483 / 2 - 0.02, 0.6469308541245706 / 2 - 0.02);
  int samples = 0, occupied = 0;
  for (double t = 0.0; t < 1.0; t += 0.02)
    for (const Vec2& p : {Vec2(c.x() - half.x() + 2 * half.x() * t, c.y() + half.y()),
                          Vec2(c.x() - half.x(), c.y() - half.y() + 2 * half.y() * t)}) {
      ++samples;
      occupied += band.at(p) == Cell::kOccupied;
      EXPECT_EQ(band.at(p), Cell::kOccupied) << "(" << p.x() << ", " << p.y() << ")";
    }
  EXPECT_EQ(occupied, samples);  // 94 of 100 before: the far corner's cells were cleared
}

TEST(OccupancyLayers, BeamsRisingOverAnIslandDoNotClearItsInside) {
  // A 1.1 m box (a check-in island) 3 m from a 1 m LiDAR: level and
  // descending beams end on its face and clear the floor in front of it;
  // rising beams pass over it to a wall 6 m away at 1.29 m. They saw nothing
  // below them: the box's inside and the floor behind it stay unknown, and
  // its face stays occupied (terminal seed 3: the inside was free and the
  // sides speckled free by those beams, and frontiers inside the island
  // cost the mission a quarter of an hour).
  OccupancyLayers flat(OccupancyOptions{});
  auto scanOf = [](const std::vector<Eigen::Vector3f>& points) {
    Scan s;
    s.rows = 1;
    s.cols = static_cast<int>(points.size());
    s.points = points;
    for (const Eigen::Vector3f& p : points) s.range.push_back(p.norm());
    s.row_elevation = {0.0f};
    s.sensor_pose = {0.0, 0.0, 0.0};
    s.sensor_height = 1.0;
    s.max_range = 20.0;
    return s;
  };
  std::vector<Eigen::Vector3f> face, over;
  for (double y = -0.5; y <= 0.5; y += 0.05) {
    for (float z : {0.1f, -0.5f}) face.emplace_back(3.02f, static_cast<float>(y), z);  // its top edge, 0.5 m
    over.emplace_back(6.02f, static_cast<float>(y), 0.29f);                            // the far wall, above the band
  }
  SegmentedScan face_seg, over_seg;
  face_seg.label.assign(face.size(), SegmentClass::kNonArch);
  over_seg.label.assign(over.size(), SegmentClass::kWall);
  ASSERT_TRUE(flat.insert(scanOf(face), face_seg));
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(flat.insert(scanOf(over), over_seg));
  const OccupancyGrid2D band = flat.band();
  for (double x : {1.05, 2.05}) EXPECT_EQ(band.at({x, 0.0}), Cell::kFree) << x;
  EXPECT_EQ(band.at({3.05, 0.0}), Cell::kOccupied);
  for (double x : {3.55, 4.55, 5.55}) EXPECT_EQ(band.at({x, 0.0}), Cell::kUnknown) << x;
}

// A person who stood where the floor was seen free, seen for 25 s, then
// left while the robot was more than 10 m away (the LiDAR's range): their
// cells stay occupied while the LiDAR sees them, and are forgotten
// forget_moved_after (20 s) after the last hit; the walls, as far out of
// range, are kept. Without forgetting the person is held for ever (office
// seed 1's dock, walled in by people who had walked there).
TEST(OccupancyLayers, WhatTurnedOccupiedWhereItWasFreeIsForgottenOnceNoBeamHitsIt) {
  auto hall = [](bool person) {
    return testing::walledRoom(
        [&](hw::sim::World& w) {
          if (person)
            w.solids.push_back(hw::sim::Prism::cylinder({6.0, 4.0}, 0.25, 0.0, 1.75, hw::sim::PointClass::kPerson));
          w.start = {3.0, 4.0, 0.0};
        },
        24.0, 8.0);
  };
  const hw::sim::Simulator empty(hall(false), hw::sim::SimOptions{}, 1), with(hall(true), hw::sim::SimOptions{}, 1);
  const CloudSegmenter segmenter(CloudSegmenterOptions{});
  const Vec2 person(6.0, 4.0);
  // The occupied cells on and around the person (0.25 m radius): those of the side the LiDAR saw.
  auto personCells = [&](const OccupancyGrid2D& band) {
    int n = 0;
    for (double y = 3.55; y < 4.5; y += 0.1)
      for (double x = 5.55; x < 6.5; x += 0.1)
        n += (Vec2(x, y) - person).norm() < 0.4 && band.at({x, y}) == Cell::kOccupied;
    return n;
  };
  // The occupied cells of the west wall's inner side (x < 0.5 m), 20 m from where the robot ends.
  auto westWall = [](const OccupancyGrid2D& band) {
    int n = 0;
    for (double y = 0.5; y < 7.5; y += 0.1)
      for (double x = 0.05; x < 0.5; x += 0.1) n += band.at({x, y}) == Cell::kOccupied;
    return n;
  };
  for (const double forget : {20.0, 0.0}) {
    SCOPED_TRACE(forget);
    OccupancyOptions o;
    o.forget_moved_after = forget;
    OccupancyLayers flat(o);
    double t = 0.0;
    auto scanAt = [&](const hw::sim::Simulator& sim, const Pose2& pose) {
      Scan scan = sim.scanFrom(pose).scan;
      scan.stamp = t;
      ASSERT_TRUE(flat.insert(scan, segmenter.segment(scan)));
      t += 0.5;
    };
    for (; t < 2.0;) scanAt(empty, {3.0, 2.0, 0.0});
    ASSERT_EQ(personCells(flat.band()), 0);
    const int wall_cells = westWall(flat.band());
    ASSERT_GT(wall_cells, 50);
    for (; t < 27.0;) scanAt(with, {3.0, 2.0, 0.0});  // seen all along: each hit renews the stamp
    EXPECT_GT(personCells(flat.band()), 2);
    EXPECT_GT(flat.movedCells(), 0);
    EXPECT_EQ(flat.forgotten(), 0);
    // Drives away with the person still there; they leave once 10 m behind.
    for (double x = 3.0; x <= 20.0; x += 0.5)
      scanAt((Vec2(x, 2.0) - person).norm() < 10.5 ? with : empty, {x, 2.0, 0.0});
    const double gone = t;  // no hit on them after this
    EXPECT_GT(personCells(flat.band()), 2);
    while (t < gone + 25.0) {
      scanAt(empty, {20.0, 2.0, 0.0});
      if (forget > 0.0 && t < gone + 10.0) {
        EXPECT_GT(personCells(flat.band()), 2) << t;
      }
    }
    EXPECT_GE(westWall(flat.band()), wall_cells);  // more seen since, none forgotten
    if (forget > 0.0) {
      EXPECT_EQ(personCells(flat.band()), 0);
      EXPECT_GT(flat.forgotten(), 0);
      EXPECT_EQ(flat.movedCells(), 0);
    } else {
      EXPECT_GT(personCells(flat.band()), 2);
      EXPECT_EQ(flat.forgotten(), 0);
    }
    // The state round trip keeps the moved cells.
    OccupancyLayers copy(o);
    ASSERT_TRUE(copy.restore(flat.state()));
    EXPECT_EQ(copy.movedCells(), flat.movedCells());
    EXPECT_EQ(copy.forgotten(), flat.forgotten());
  }
}

TEST(OccupancyLayers, ATrolleyPutOnFloorSeenBareIsToldFromOneThatStoodThere) {
  const Pose2 trolley{8.0, 4.0, 0.3};
  auto hall = [&](bool with_trolley) {
    return testing::walledRoom(
        [&](hw::sim::World& w) {
          if (with_trolley) w.trolleys.push_back({trolley});
          w.start = {3.0, 4.0, 0.0};
        },
        16.0, 8.0);
  };
  const hw::sim::Simulator empty(hall(false), hw::sim::SimOptions{}, 1), with(hall(true), hw::sim::SimOptions{}, 1);
  const CloudSegmenter segmenter(CloudSegmenterOptions{});
  const Polygon2 footprint = hw::sim::TrolleyModel::footprint(trolley);
  // The robot drives past it along y = 2 m and back, within 4 m (near_range) of it.
  auto drive = [&](OccupancyLayers& layers, double& t, const hw::sim::Simulator& sim) {
    for (double x = 4.0; x <= 12.0; x += 0.25) {
      Scan scan = sim.scanFrom({x, 2.0, 0.0}).scan;
      scan.stamp = t;
      ASSERT_TRUE(layers.insert(scan, segmenter.segment(scan)));
      t += 0.25;
    }
  };
  // From 0 s, and from a ROS stamp (s since 1970: a float of it has steps of 128 s).
  for (const double t0 : {0.0, 1.7e9}) {
    SCOPED_TRACE(t0);
    // There all along: the LiDAR hits its frame when it first sees the floor about it.
    OccupancyLayers stood{OccupancyOptions{}};
    double t = t0;
    drive(stood, t, with);
    drive(stood, t, with);
    const OccupancyLayers::Appearance a = stood.appearedInside(footprint, 5.0);
    EXPECT_GE(a.occupied, 8);
    EXPECT_LT(a.appeared, 0.7 * a.occupied) << a.appeared << " of " << a.occupied;
    // Put there after the robot drove past the bare floor.
    OccupancyLayers put{OccupancyOptions{}};
    t = t0;
    drive(put, t, empty);
    EXPECT_EQ(put.appearedInside(footprint, 5.0).occupied, 0);
    drive(put, t, with);
    const OccupancyLayers::Appearance b = put.appearedInside(footprint, 5.0);
    EXPECT_GE(b.occupied, 8);
    EXPECT_GE(b.appeared, 0.7 * b.occupied) << b.appeared << " of " << b.occupied;
    // Hit within `after` of being seen bare: the same sweep, not something put there.
    EXPECT_EQ(put.appearedInside(footprint, 1e4).appeared, 0);
    // The state round trip keeps both stamps.
    OccupancyLayers copy{OccupancyOptions{}};
    ASSERT_TRUE(copy.restore(put.state()));
    EXPECT_EQ(copy.appearedInside(footprint, 5.0).appeared, b.appeared);
    // Cleared (a grasped trolley's place): nothing there, and what comes next is new.
    copy.clearArea(footprint);
    EXPECT_EQ(copy.appearedInside(footprint, 5.0).occupied, 0);
  }
}

// What the LiDAR has not seen from near since a moment: where a trolley
// moved before it could stand (SelectSearchViewpoint). The robot drives the
// west half of a 16 m hall, then (later) the east half: since the east
// drive began, the west end is stale and the east end is not.
TEST(OccupancyLayers, TellWhereTheLidarHasNotSeenFromNearSinceAMoment) {
  const hw::sim::Simulator sim(testing::walledRoom(
                                   [](hw::sim::World& w) {
                                     w.start = {2.0, 4.0, 0.0};
                                   },
                                   16.0, 8.0),
                               hw::sim::SimOptions{}, 1);
  const CloudSegmenter segmenter(CloudSegmenterOptions{});
  for (const double t0 : {0.0, 1.7e9}) {  // from 0 s, and from a ROS stamp
    SCOPED_TRACE(t0);
    OccupancyLayers layers{OccupancyOptions{}};
    double t = t0;
    auto drive = [&](double x0, double x1) {
      for (double x = x0; x <= x1; x += 0.5) {
        Scan scan = sim.scanFrom({x, 4.0, 0.0}).scan;
        scan.stamp = t;
        ASSERT_TRUE(layers.insert(scan, segmenter.segment(scan)));
        t += 0.5;
      }
    };
    drive(2.0, 5.0);
    const double east_from = t + 100.0;
    t = east_from;
    drive(11.0, 14.0);
    const OccupancyGrid2D band = layers.band();
    auto staleIn = [](const std::vector<uint8_t>& m, const OccupancyGrid2D& g, const Vec2& p) {
      int ix = 0, iy = 0;
      if (!g.cellOf(p, &ix, &iy)) {
        ADD_FAILURE() << "outside the grid: " << p.transpose();
        return false;
      }
      return m[static_cast<size_t>(iy) * g.width + ix] != 0;
    };
    auto staleAt = [&](const std::vector<uint8_t>& m, const Vec2& p) { return staleIn(m, band, p); };
    const std::vector<uint8_t> since_east = layers.notSeenNearSince(east_from, band);
    ASSERT_EQ(since_east.size(), band.cells.size());
    EXPECT_TRUE(staleAt(since_east, {1.5, 4.0})) << "seen only before";
    EXPECT_FALSE(staleAt(since_east, {13.0, 4.0})) << "seen since";
    EXPECT_FALSE(staleAt(since_east, {13.0, 6.5}));
    // Since the start, nothing the robot drove by; after the last scan, all.
    const std::vector<uint8_t> since_start = layers.notSeenNearSince(t0, band);
    EXPECT_FALSE(staleAt(since_start, {1.5, 4.0}));
    EXPECT_FALSE(staleAt(since_start, {13.0, 4.0}));
    const std::vector<uint8_t> after_all = layers.notSeenNearSince(t + 1.0, band);
    EXPECT_TRUE(staleAt(after_all, {13.0, 4.0}));
    // A grid other than the layers': cells outside them count as not seen.
    OccupancyGrid2D wider = band;
    wider.origin -= Vec2(5.0, 0.0);
    const std::vector<uint8_t> shifted = layers.notSeenNearSince(t0, wider);
    EXPECT_TRUE(staleIn(shifted, wider, {band.origin.x() - 1.0, 4.0}));
    EXPECT_FALSE(staleIn(shifted, wider, {1.5, 4.0}));
    // The state round trip keeps the stamps.
    OccupancyLayers copy{OccupancyOptions{}};
    ASSERT_TRUE(copy.restore(layers.state()));
    EXPECT_EQ(copy.notSeenNearSince(east_from, band), since_east);
    // A state saved before the stamps (map version 4): everything counts as not seen.
    OccupancyLayers::State old = layers.state();
    old.near_last.clear();
    OccupancyLayers before{OccupancyOptions{}};
    ASSERT_TRUE(before.restore(old));
    EXPECT_TRUE(staleAt(before.notSeenNearSince(t0, band), {13.0, 4.0}));
  }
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
