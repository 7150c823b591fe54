// The HybridMapper on simulated scans: self masking, the camera-frustum
// proposal filter, frontiers on a half-seen and a fully seen room, room ids
// over a sweep, save/load, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "tests/support/temp_dir.h"
#include "tests/world_model/test_rooms.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::world_model {
namespace {

hw::sim::SimOptions simOptions() { return {}; }

/// Two 6 x 8 m rooms joined by a 1.2 m door at x = 6; the walls overlap at
/// the corners (a closed building); the robot starts in the first.
hw::sim::World twoRoomsAndADoor() {
  hw::sim::World w;
  w.default_ceiling = 3.0;
  for (const auto& [a, b] : {std::pair<Vec2, Vec2>{{-0.1, 0}, {12.1, 0}},
                             {{12, -0.1}, {12, 8.1}},
                             {{12.1, 8}, {-0.1, 8}},
                             {{0, 8.1}, {0, -0.1}},
                             {{6, 0}, {6, 3.4}},
                             {{6, 4.6}, {6, 8}}})
    w.solids.push_back(hw::sim::Prism::wall(a, b, 0.2));
  w.start = {2.0, 4.0, 0.0};
  w.dock = {{1.0, 1.0, 0.0}, 0.5};
  w.fitBounds(0.5);
  return w;
}

/// Places the simulated robot along `route` (straight legs, facing along
/// each, every `step` metres: placed, not driven) and hands each scan to
/// `on_scan`.
template <typename OnScan>
void placeAlong(hw::sim::Simulator& sim, const std::vector<Vec2>& route, double step, OnScan&& on_scan) {
  for (size_t k = 1; k < route.size(); ++k) {
    const Vec2 d = route[k] - route[k - 1];
    const double yaw = std::atan2(d.y(), d.x());
    for (double s = 0.0; s <= d.norm(); s += step) {
      const Vec2 p = route[k - 1] + d * (s / d.norm());
      sim.stepTo({p.x(), p.y(), yaw});
      while (auto scan = sim.pollScan()) on_scan(*scan);
    }
  }
}

TEST(HybridMapper, MasksTheRobotsBodyAndItsLoad) {
  RobotModel robot;
  Scan s;
  s.rows = 1;
  s.cols = 4;
  s.sensor_height = robot.lidar.height;
  // Sensor frame: the body's front at x = 0.65, the load to 1.40; a wall at 3 m.
  s.points = {{0.5f, 0.0f, -0.5f}, {1.2f, 0.1f, -0.4f}, {3.0f, 0.0f, -0.5f}, {0.5f, 0.0f, 0.5f}};
  s.range = {0.7f, 1.3f, 3.0f, 0.7f};
  Scan a = s;
  EXPECT_EQ(maskSelf(&a, robot, false, 0.1, 0.1), 1);  // the body only; the point above it stays
  EXPECT_EQ(a.range[0], 0.0f);
  EXPECT_GT(a.range[1], 0.0f);
  Scan b = s;
  EXPECT_EQ(maskSelf(&b, robot, true, 0.1, 0.1), 2);  // and the held trolley
  EXPECT_EQ(b.range[1], 0.0f);
  EXPECT_GT(b.range[2], 0.0f);
  EXPECT_GT(b.range[3], 0.0f);
}

TEST(HybridMapper, ProposalsInTheCamerasViewAreLeftToTheCamera) {
  // One trolley ahead of the robot (in the frustum), one behind it.
  for (const bool ahead : {true, false}) {
    SCOPED_TRACE(ahead ? "ahead" : "behind");
    hw::sim::World w = testing::walledRoom([&](hw::sim::World& room) {
      room.trolleys.push_back({{ahead ? 7.0 : 1.8, 4.0, 0.0}});
    });
    hw::sim::Simulator sim(w, simOptions(), 1);
    HybridMapper m({}, RobotModel{});
    ASSERT_EQ(inCameraView(RobotModel{}, sim.pose(), w.trolleys[0].pose.position()), ahead);
    for (int i = 0; i < 6; ++i) {
      sim.step();
      while (auto scan = sim.pollScan()) m.update(*scan);
    }
    int near_trolley = 0;
    for (const TrackedProposal& p : m.map().proposals)
      near_trolley += (p.centroid - w.trolleys[0].pose.position()).norm() < 0.5;
    EXPECT_EQ(near_trolley, ahead ? 0 : 1);
  }
}

TEST(HybridMapper, FrontiersOnAHalfSeenRoomAndNoneOnceItIsSeen) {
  // Two rooms joined by a door; from the first, the second is half seen.
  const hw::sim::World w = twoRoomsAndADoor();
  hw::sim::Simulator sim(w, simOptions(), 1);
  HybridMapper m({}, RobotModel{});
  for (int i = 0; i < 4; ++i) {
    sim.step();
    while (auto scan = sim.pollScan()) m.update(*scan);
  }
  m.updateLayout();
  ASSERT_FALSE(m.map().frontiers.empty());
  bool beyond_door = false;
  for (const Frontier& f : m.map().frontiers) beyond_door = beyond_door || f.target.x() > 6.0;
  EXPECT_TRUE(beyond_door) << "the second room is to be explored";
  // The unknown beyond the door is not a small pocket: the outside, or the
  // unseen part of a room (several m²).
  for (const Frontier& f : m.map().frontiers) {
    if (f.target.x() > 6.0) {
      EXPECT_TRUE(f.pocket_area < 0.0 || f.pocket_area > 4.0) << f.pocket_area;
    }
  }
  // No frontier cell touches an occupied cell.
  for (const Frontier& f : m.map().frontiers)
    for (const Vec2& c : f.cells)
      for (double dx : {-0.1, 0.0, 0.1})
        for (double dy : {-0.1, 0.0, 0.1}) EXPECT_NE(m.map().band.at(c + Vec2(dx, dy)), Cell::kOccupied);
  // After a sweep of both rooms: no frontier left, two rooms.
  std::vector<int> ids_when_complete;
  int id_changes = 0;
  std::map<int, int> frozen_cells;
  // Through both rooms along a scripted route (placed, not driven).
  const std::vector<Vec2> route{{2.0, 4.0}, {2.0, 2.0}, {4.5, 2.0},  {4.5, 6.0},  {2.0, 6.0}, {4.0, 4.0},
                                {8.0, 4.0}, {8.0, 2.0}, {10.5, 2.0}, {10.5, 6.0}, {8.0, 6.0}, {9.0, 4.0}};
  placeAlong(sim, route, 0.05, [&](const Scan& scan) {
    m.update(scan);
    for (const MapRoom& r : m.map().rooms) {
      if (!r.complete) continue;
      const auto it = frozen_cells.find(r.id);
      if (it == frozen_cells.end())
        frozen_cells[r.id] = r.cells;
      else
        id_changes += it->second != r.cells;  // a complete room keeps its cells
    }
  });
  m.updateLayout();
  if (std::getenv("DUMP_MAP")) m.save(std::getenv("DUMP_MAP"));
  EXPECT_TRUE(m.map().frontiers.empty()) << m.map().frontiers.size() << " left, first at ("
                                         << (m.map().frontiers.empty() ? 0.0 : m.map().frontiers[0].target.x()) << ", "
                                         << (m.map().frontiers.empty() ? 0.0 : m.map().frontiers[0].target.y()) << ")";
  EXPECT_EQ(m.map().rooms.size(), 2u);
  EXPECT_EQ(id_changes, 0);
  EXPECT_FALSE(frozen_cells.empty()) << "rooms become complete";
  // Each room's id at its centre stays the one it had when it became complete.
  EXPECT_NE(m.map().roomAt({3.0, 4.0}), m.map().roomAt({9.0, 4.0}));
  // The two rooms share the door's border (the paper's "shares edges"):
  // each has the other as its neighbour, though both froze with the door's
  // line in neither.
  for (const MapRoom& r : m.map().rooms) EXPECT_EQ(r.neighbours, 1) << "room " << r.id;
  // The layout's geometry: each room's polygon holds its centre and traces
  // its cells (through the border cells' centres: a little less than their
  // area), most of the 5.8 x 7.8 m inside the walls; the wall segments lie
  // on the walls.
  for (const MapRoom& r : m.map().rooms) {
    ASSERT_GE(r.polygon.size(), 4u) << "room " << r.id;
    const double cells_area = r.cells * m.map().walls.resolution * m.map().walls.resolution;
    EXPECT_GT(signedArea(r.polygon), 0.85 * cells_area) << "room " << r.id;
    EXPECT_LT(signedArea(r.polygon), 1.02 * cells_area) << "room " << r.id;
    EXPECT_GT(signedArea(r.polygon), 0.8 * 5.8 * 7.8) << "room " << r.id;
    EXPECT_TRUE(pointInPolygon(r.polygon, r.id == m.map().roomAt({3.0, 4.0}) ? Vec2(3.0, 4.0) : Vec2(9.0, 4.0)));
  }
  ASSERT_GE(m.map().wall_segments.size(), 7u);  // four outer walls, the middle wall's two pieces, and more faces
  double along_walls = 0.0;
  for (const WallSegment& ws : m.map().wall_segments) {
    const Vec2 mid = 0.5 * (ws.a + ws.b);
    const double to_wall = std::min({std::abs(mid.x()), std::abs(mid.x() - 12.0), std::abs(mid.x() - 6.0),
                                     std::abs(mid.y()), std::abs(mid.y() - 8.0)});
    EXPECT_LT(to_wall, 0.3) << "segment " << ws.id << " (" << ws.a.x() << ", " << ws.a.y() << ") - (" << ws.b.x()
                            << ", " << ws.b.y() << ")";
    along_walls += ws.length();
  }
  EXPECT_GT(along_walls, 2 * 12.0 + 2 * 8.0);  // every wall covered (both faces count)
}

// The shadow of a tall cabinet in a closed room, seen past on both sides, is
// an enclosed pocket of a few m² (Frontier::pocket_area): target selection
// may leave it for last (skills.targets.pocket_area).
TEST(HybridMapper, TheShadowOfACabinetIsASmallPocket) {
  hw::sim::World w;
  w.default_ceiling = 3.0;
  for (const auto& [a, b] : {std::pair<Vec2, Vec2>{{-0.1, 0}, {10.1, 0}},
                             {{10, -0.1}, {10, 8.1}},
                             {{10.1, 8}, {-0.1, 8}},
                             {{0, 8.1}, {0, -0.1}}})
    w.solids.push_back(hw::sim::Prism::wall(a, b, 0.2));
  // 2.0 x 0.6 m, 2 m tall, across the room from the robot.
  w.solids.push_back(hw::sim::Prism::box({6.0, 4.0}, {0.6, 2.0}, 0.0, 0.0, 2.0, hw::sim::PointClass::kObstacle));
  w.start = {2.0, 4.0, 0.0};
  w.dock = {{1.0, 1.0, 0.0}, 0.5};
  w.fitBounds(0.5);
  WorldModelOptions o;
  o.frontiers.near_only = false;
  hw::sim::Simulator sim(w, simOptions(), 1);
  HybridMapper m(o, RobotModel{});
  // Along the near wall, so that the far wall is seen past both sides of
  // the cabinet: what none of the places saw is a triangle behind it (about 2 m²).
  placeAlong(sim, {{2.0, 1.0}, {2.0, 7.0}}, 0.25, [&](const Scan& scan) { m.update(scan); });
  m.updateLayout();
  bool behind = false;
  for (const Frontier& f : m.map().frontiers) {
    if (f.target.x() < 6.0) continue;
    behind = true;
    EXPECT_GT(f.pocket_area, 0.5) << "(" << f.target.x() << ", " << f.target.y() << ")";
    EXPECT_LT(f.pocket_area, 8.0) << "(" << f.target.x() << ", " << f.target.y() << ")";
  }
  EXPECT_TRUE(behind) << "the shadow behind the cabinet is to be explored";
}

// The object search (frontiers.near_only): an obstacle the LiDAR saw only
// from beyond near_range is still to be explored, like free space seen only
// from there — a trolley in a corner seen from 4.5 m was too thin for a
// proposal, became an obstacle and was never looked at again (held-out
// office seed 7). Here a knee-high cabinet closes the end of a 2 m wide
// room, its face 4.15 m from the LiDAR: the free floor before it is all
// but a strip seen near, its inside too small for a pocket of its own.
TEST(HybridMapper, AnObstacleSeenOnlyFromFarIsStillToBeExplored) {
  const RobotModel robot;
  const Pose2 start{1.0, 1.0, 0.0};
  const double sensor_x = start.x + robot.lidar.x;
  const double face = sensor_x + 4.15, end = face + 0.7;
  hw::sim::World w;
  w.default_ceiling = 3.0;
  for (const auto& [a, b] : {std::pair<Vec2, Vec2>{{-0.1, 0}, {end + 0.1, 0}},
                             {{end, -0.1}, {end, 2.1}},
                             {{end + 0.1, 2}, {-0.1, 2}},
                             {{0, 2.1}, {0, -0.1}}})
    w.solids.push_back(hw::sim::Prism::wall(a, b, 0.2));
  w.solids.push_back(hw::sim::Prism::box({face + 0.3, 1.0}, {0.6, 1.8}, 0.0, 0.0, 1.0, hw::sim::PointClass::kObstacle));
  w.start = start;
  w.dock = {{0.8, 1.5, 0.0}, 0.3};
  w.fitBounds(0.5);
  auto frontierAtTheCabinet = [&](const HybridMapper& m) {
    for (const Frontier& f : m.map().frontiers)
      if ((f.target - Vec2(face, 1.0)).norm() < 1.2) return true;
    return false;
  };
  for (const bool near_only : {true, false}) {
    SCOPED_TRACE(near_only ? "object search" : "exploration only");
    WorldModelOptions o;
    o.frontiers.near_only = near_only;
    hw::sim::Simulator sim(w, simOptions(), 1);
    HybridMapper m(o, robot);
    for (int i = 0; i < 4; ++i) {
      sim.step();
      while (auto scan = sim.pollScan()) m.update(*scan);
    }
    m.updateLayout();
    ASSERT_EQ(m.map().band.at({face + 0.02, 1.0}), Cell::kOccupied) << "the cabinet's face is mapped";
    EXPECT_EQ(frontierAtTheCabinet(m), near_only) << m.map().frontiers.size() << " frontiers";
    // Seen from 2 m, nothing is left to explore there.
    sim.stepTo({start.x + 2.0, start.y, 0.0});
    for (int i = 0; i < 4; ++i) {
      sim.step();
      while (auto scan = sim.pollScan()) m.update(*scan);
    }
    m.updateLayout();
    EXPECT_FALSE(frontierAtTheCabinet(m));
  }
}

// A check-in counter taller than the LiDAR (1.1 m against 1.0 m) is never
// seen into. Over a mission, beams grazing its faces cleared stretches of
// them (a face cell also holds free floor before the face: 7–8 cells of a
// counter's face in terminal seed 3's map, stop 26), and the unknown inside
// met the free floor there: frontiers on the counter that no view closes
// (the robot came back to the same faces for 2000 s). Here one stretch of
// a face is cleared as those were; the obstacle layer holds the counter's
// outline with its inside filled (fillPockets), and the unknown inside it
// is no frontier.
TEST(HybridMapper, TheInsideOfACounterTallerThanTheLidarIsNoFrontier) {
  hw::sim::World w;
  w.default_ceiling = 4.0;
  for (const auto& [a, b] : {std::pair<Vec2, Vec2>{{-0.1, 0}, {16.1, 0}},
                             {{16, -0.1}, {16, 9.1}},
                             {{16.1, 9}, {-0.1, 9}},
                             {{0, 9.1}, {0, -0.1}}})
    w.solids.push_back(hw::sim::Prism::wall(a, b, 0.2));
  const Vec2 counter{8.0, 4.63}, size{9.0, 2.0};  // faces mid-cell, as they mostly are
  w.solids.push_back(hw::sim::Prism::box(counter, size, 0.0, 0.0, 1.1, hw::sim::PointClass::kObstacle));
  w.start = {1.5, 1.5, 0.0};
  w.dock = {{1.0, 1.0, 0.0}, 0.5};
  w.fitBounds(0.5);
  // Round the counter 1.4 m from its faces (placed, not driven).
  const double x0 = counter.x() - size.x() / 2 - 1.4, x1 = counter.x() + size.x() / 2 + 1.4;
  const double y0 = counter.y() - size.y() / 2 - 1.4, y1 = counter.y() + size.y() / 2 + 1.4;
  const std::vector<Vec2> route{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
  const double north = counter.y() + size.y() / 2;
  const Polygon2 gap{{7.0, north - 0.12}, {8.2, north - 0.12}, {8.2, north + 0.15}, {7.0, north + 0.15}};
  auto onTheCounter = [&](const HybridMap& map) {
    int n = 0;
    for (const Frontier& f : map.frontiers)
      n += std::abs(f.target.x() - counter.x()) < size.x() / 2 + 0.3 &&
           std::abs(f.target.y() - counter.y()) < size.y() / 2 + 0.3;
    return n;
  };
  hw::sim::Simulator sim(w, simOptions(), 1);
  HybridMapper m({}, RobotModel{});
  ASSERT_TRUE(m.options().frontiers.obstacle_insides_known) << "the default";
  placeAlong(sim, route, 0.05, [&](const Scan& scan) { m.update(scan); });
  m.updateLayout();
  int unknown_inside = 0;
  for (double x = counter.x() - size.x() / 2 + 0.05; x < counter.x() + size.x() / 2; x += 0.1)
    unknown_inside += m.map().band.at({x, counter.y()}) == Cell::kUnknown;
  EXPECT_GT(unknown_inside, 80) << "the LiDAR does not see into the counter";
  bool covered = false;
  for (const MapObstacle& ob : m.map().obstacle_layer) covered = covered || pointInPolygon(ob.polygon, counter);
  EXPECT_TRUE(covered) << "the obstacle layer holds the counter, its inside filled";
  EXPECT_EQ(onTheCounter(m.map()), 0) << "the faces seen whole";
  m.clearArea(gap);
  m.updateLayout();
  EXPECT_EQ(onTheCounter(m.map()), 0);
  // The same map without the rule: the unknown inside meets the floor
  // through the gap.
  testsupport::TempDir dir;
  m.save(dir.path().string());
  WorldModelOptions without;
  without.frontiers.obstacle_insides_known = false;
  HybridMapper l = HybridMapper::load(dir.path().string(), without, RobotModel{});
  l.updateLayout();
  EXPECT_GT(onTheCounter(l.map()), 0);
}

// Also with the layout on the worker thread, saved while a layout update
// is still on it (started on scan 10, due on scan 15, saved after 12).
class SaveAndLoad : public ::testing::TestWithParam<bool> {};

TEST_P(SaveAndLoad, GiveTheSameMapAndContinueIdentically) {
  testsupport::TempDir dir;
  hw::sim::World w = testing::walledRoom([](hw::sim::World& room) {
    room.trolleys.push_back({{2.0, 6.0, 0.3}});
    room.solids.push_back(hw::sim::Prism::box({8.0, 2.5}, {0.8, 0.6}, 0.3, 0.0, 1.0, hw::sim::PointClass::kObstacle));
  });
  hw::sim::Simulator sim(w, simOptions(), 3);
  WorldModelOptions o;
  o.mapper.layout_thread = GetParam();
  HybridMapper m(o, RobotModel{});
  std::vector<Scan> scans;
  for (int i = 0; i < 60; ++i) {
    sim.command({0.8, 0.2});
    sim.step();
    while (auto scan = sim.pollScan()) scans.push_back(*scan);
  }
  ASSERT_GE(scans.size(), 25u);
  const size_t half = 12;
  for (size_t i = 0; i < half; ++i) m.update(scans[i]);
  m.save(dir.path().string());
  HybridMapper l = HybridMapper::load(dir.path().string(), o, RobotModel{});
  auto same = [](const HybridMap& a, const HybridMap& b) {
    EXPECT_EQ(a.band.cells, b.band.cells);
    EXPECT_EQ(a.walls.cells, b.walls.cells);
    EXPECT_EQ(a.room_label, b.room_label);
    ASSERT_EQ(a.rooms.size(), b.rooms.size());
    for (size_t i = 0; i < a.rooms.size(); ++i) {
      EXPECT_EQ(a.rooms[i].id, b.rooms[i].id);
      EXPECT_EQ(a.rooms[i].polygon, b.rooms[i].polygon);
    }
    ASSERT_EQ(a.wall_segments.size(), b.wall_segments.size());
    for (size_t i = 0; i < a.wall_segments.size(); ++i) {
      EXPECT_EQ(a.wall_segments[i].id, b.wall_segments[i].id);
      EXPECT_EQ(a.wall_segments[i].a, b.wall_segments[i].a);
      EXPECT_EQ(a.wall_segments[i].b, b.wall_segments[i].b);
    }
    ASSERT_EQ(a.proposals.size(), b.proposals.size());
    for (size_t i = 0; i < a.proposals.size(); ++i) {
      EXPECT_EQ(a.proposals[i].id, b.proposals[i].id);
      EXPECT_EQ(a.proposals[i].centroid, b.proposals[i].centroid);
      EXPECT_EQ(a.proposals[i].state, b.proposals[i].state);
    }
    ASSERT_EQ(a.frontiers.size(), b.frontiers.size());
    for (size_t i = 0; i < a.frontiers.size(); ++i) EXPECT_EQ(a.frontiers[i].target, b.frontiers[i].target);
    ASSERT_EQ(a.obstacle_layer.size(), b.obstacle_layer.size());
    for (size_t i = 0; i < a.obstacle_layer.size(); ++i) {
      EXPECT_EQ(a.obstacle_layer[i].id, b.obstacle_layer[i].id);
      EXPECT_EQ(a.obstacle_layer[i].polygon, b.obstacle_layer[i].polygon);
    }
    EXPECT_EQ(a.scans, b.scans);
  };
  same(m.map(), l.map());
  EXPECT_FALSE(m.map().obstacle_layer.empty());
  for (size_t i = half; i < scans.size(); ++i) {
    m.update(scans[i]);
    l.update(scans[i]);
  }
  same(m.map(), l.map());
  EXPECT_GE(m.map().layout_updates, 3);
}

INSTANTIATE_TEST_SUITE_P(HybridMapper, SaveAndLoad, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? std::string("LayoutOnTheWorker") : std::string("LayoutOnTheScan");
                         });

// mapper.layout_thread: the layout started on scan k comes into the map on
// scan k + layout_lag, and it is the layout the mapper without the thread
// computes on scan k — the same rooms (ids, polygons), labels, frontiers
// and wall segments. Never a function of how long the thread took.
TEST(HybridMapper, TheLayoutOnTheWorkerIsTheLayoutOfItsScanAppliedLagScansLater) {
  const hw::sim::World w = twoRoomsAndADoor();
  hw::sim::Simulator sim(w, simOptions(), 1);
  std::vector<Scan> scans;
  const std::vector<Vec2> route{{2.0, 4.0}, {4.5, 2.0}, {4.0, 4.0}, {8.0, 4.0}, {10.5, 6.0}, {9.0, 2.0}};
  placeAlong(sim, route, 0.1, [&](const Scan& scan) { scans.push_back(scan); });
  ASSERT_GE(scans.size(), 60u);
  WorldModelOptions on_the_scan, threaded;
  on_the_scan.mapper.layout_thread = false;
  threaded.mapper.layout_thread = true;
  threaded.mapper.layout_lag = 3;
  HybridMapper here(on_the_scan, RobotModel{}), worker(threaded, RobotModel{});
  struct Layout {
    std::vector<MapRoom> rooms;
    std::vector<WallSegment> walls;
    std::vector<Vec2> frontiers;
    std::vector<int> at_probes;
  };
  std::vector<Vec2> probes;
  for (double x = 0.5; x < 12.0; x += 0.7)
    for (double y = 0.5; y < 8.0; y += 0.7) probes.push_back({x, y});
  auto layoutOf = [&](const HybridMap& map) {
    Layout l{map.rooms, map.wall_segments, {}, {}};
    for (const Frontier& f : map.frontiers) l.frontiers.push_back(f.target);
    for (const Vec2& p : probes) l.at_probes.push_back(map.roomAt(p));
    return l;
  };
  std::map<int, Layout> computed;  // scan count -> the layout the mapper without the thread computed on it
  int compared = 0;
  for (const Scan& scan : scans) {
    here.update(scan);
    worker.update(scan);
    const int k = here.map().scans;
    ASSERT_EQ(worker.map().scans, k);
    if (here.lastTimes().layout_ran) computed.emplace(k, layoutOf(here.map()));
    if (k == 1) continue;  // the first layout runs on its scan in both
    EXPECT_EQ(worker.lastTimes().layout_applied, k - 3 > 1 && computed.count(k - 3) > 0) << "scan " << k;
    if (!worker.lastTimes().layout_applied) continue;
    const Layout& want = computed.at(k - 3);
    const Layout got = layoutOf(worker.map());
    ASSERT_EQ(got.rooms.size(), want.rooms.size()) << "scan " << k;
    for (size_t i = 0; i < got.rooms.size(); ++i) {
      EXPECT_EQ(got.rooms[i].id, want.rooms[i].id);
      EXPECT_EQ(got.rooms[i].polygon, want.rooms[i].polygon);
      EXPECT_EQ(got.rooms[i].complete, want.rooms[i].complete);
    }
    ASSERT_EQ(got.walls.size(), want.walls.size());
    for (size_t i = 0; i < got.walls.size(); ++i) EXPECT_EQ(got.walls[i].a, want.walls[i].a);
    EXPECT_EQ(got.frontiers, want.frontiers) << "scan " << k;
    EXPECT_EQ(got.at_probes, want.at_probes) << "scan " << k;
    ++compared;
  }
  EXPECT_GE(compared, 4);
  EXPECT_EQ(here.map().band.cells, worker.map().band.cells) << "the grids do not depend on the layout";
}

TEST(HybridMapper, MalformedSaveIsRejectedWithItsLine) {
  testsupport::TempDir dir;
  HybridMapper m({}, RobotModel{});
  m.save(dir.path().string());
  {
    std::ofstream out(dir.path() / "hybrid_map.txt");
    out << "trolleybot-hybrid-map 1\ngrid 0x0p+0 0x0p+0 abc 0 0\n";
  }
  try {
    HybridMapper::load(dir.path().string(), {}, RobotModel{});
    ADD_FAILURE() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hybrid_map.txt:2"), std::string::npos) << e.what();
  }
}

TEST(HybridMapper, BadScansChangeNothingButTheWarnings) {
  HybridMapper m({}, RobotModel{});
  Scan empty;
  m.update(empty);
  Scan nan_pose;
  nan_pose.rows = 1;
  nan_pose.cols = 1;
  nan_pose.points = {{1.0f, 0.0f, 0.0f}};
  nan_pose.range = {1.0f};
  nan_pose.sensor_pose = {std::nan(""), 0.0, 0.0};
  m.update(nan_pose);
  EXPECT_EQ(m.warnings(), 2);
  EXPECT_EQ(m.map().scans, 0);
  EXPECT_TRUE(m.map().frontiers.empty());
  // A scan that sees nothing (all beams lost): mapped, no crash.
  hw::sim::World w = testing::walledRoom();
  hw::sim::Simulator sim(w, simOptions(), 1);
  Scan blind = sim.lastScan()->scan;
  for (auto& r : blind.range) r = 0.0f;
  for (auto& p : blind.points) p = Eigen::Vector3f::Constant(std::nanf(""));
  m.update(blind);
  EXPECT_EQ(m.map().scans, 1);
}

}  // namespace
}  // namespace trolleybot::world_model
