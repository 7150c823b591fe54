// Whole missions under the simulator's injected faults (sim.faults): what the
// mission and its trees do when a grasp fails, a trolley slips out, the
// LiDAR goes silent or repeats itself, or the camera sees things.

#include <gtest/gtest.h>

#include <cstdio>

#include "nodes/mission_nodes.h"
#include "tests/support/mission_fixture.h"
#include "world_model/obstacle_layer.h"

namespace trolleybot::nodes {
namespace {

using testsupport::MissionFixture;
using testsupport::oneRoom;
using testsupport::twoRooms;

const std::string kTrees = std::string(TROLLEYBOT_SOURCE_DIR) + "/trees";

std::unique_ptr<MissionFixture> faulty(hw::sim::World w, const hw::sim::FaultOptions& faults, uint64_t seed = 1) {
  return std::make_unique<MissionFixture>(std::move(w), skills::SkillsOptions{}, seed, true,
                                          world_model::WorldModelOptions{}, faults);
}

/// twoRooms explored without faults: the coverage a faulty mission must reach too.
double cleanCoverage(const std::string& tree) {
  MissionFixture f(twoRooms(), skills::SkillsOptions{}, 3);
  const MissionResult r = f.runFile(kTrees + tree, 600.0);
  EXPECT_EQ(r.outcome, "complete") << f.eventsText();
  return f.sim.coverage().fraction();
}

TEST(FaultyMission, AGraspThatFailsIsTriedAgainByTheTree) {
  hw::sim::FaultOptions faults;
  faults.grasp_failure = 0.5;
  auto f = faulty(oneRoom({{6.5, 2.0, 0.0}}), faults, 5);
  const MissionResult r = f->runFile(kTrees + "/find_and_fetch.xml", 600.0);
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  ASSERT_GE(f->sim.faultCounts().grasps_failed, 1) << "this seed's first grasp holds: pick another";
  EXPECT_EQ(f->sim.collectedCount(), 1) << f->eventsText();
  EXPECT_TRUE(f->sim.collisions().empty());
  EXPECT_NE(f->eventsText().find("injected fault"), std::string::npos) << f->eventsText();
}

TEST(FaultyMission, ATrolleyThatSlipsOutOnTheWayIsGoneBackForAndCollected) {
  hw::sim::FaultOptions faults;
  faults.slip_interval = 15.0;
  auto f = faulty(oneRoom({{6.5, 2.0, 0.0}}, 12.0, 6.0), faults, 1);
  const MissionResult r = f->runFile(kTrees + "/find_and_fetch.xml", 900.0);
  const int slips = f->sim.faultCounts().slips;
  ASSERT_GE(slips, 1) << "no slip with this seed: pick another";
  ASSERT_LE(slips, 3) << "more slips than the tree goes back for: pick another seed";
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  EXPECT_EQ(f->sim.collectedCount(), 1) << f->eventsText();
  // Every slip noticed, the same trolley each time.
  const std::string events = f->eventsText();
  int noticed = 0;
  for (size_t at = events.find("slipped out of the gripper"); at != std::string::npos;
       at = events.find("slipped out of the gripper", at + 1))
    ++noticed;
  EXPECT_EQ(noticed, slips) << events;
  ASSERT_EQ(f->ctx.trolleys.trolleys().size(), 1u) << events;
  EXPECT_EQ(f->ctx.trolleys.trolleys()[0].slips, slips);
  EXPECT_EQ(f->ctx.trolleys.trolleys()[0].state, skills::KnownTrolley::State::kCollected);
  EXPECT_TRUE(f->sim.collisions().empty());
}

TEST(FaultyMission, ThroughBurstsOfLostLidarFramesTheRobotStopsAndCarriesOn) {
  hw::sim::FaultOptions faults;
  faults.lidar_burst_interval = 8.0;
  faults.lidar_burst_min = 1.0;
  faults.lidar_burst_max = 2.0;
  auto f = faulty(twoRooms(), faults, 3);
  const MissionResult r = f->runFile(kTrees + "/explore_only.xml", 600.0);
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  EXPECT_GE(f->sim.faultCounts().bursts, 2);
  // It stopped when blind (a burst is longer than safety.scan_timeout), and touched nothing.
  EXPECT_GT(r.blind_stops, 0);
  EXPECT_NE(f->eventsText().find("no LiDAR frame for"), std::string::npos);
  EXPECT_TRUE(f->sim.collisions().empty());
  EXPECT_GE(f->sim.coverage().fraction(), 0.97 * cleanCoverage("/explore_only.xml")) << f->eventsText();
}

TEST(FaultyMission, FramesAFrozenDriverRepeatsAreNotMapped) {
  hw::sim::FaultOptions faults;
  faults.lidar_frozen_rate = 0.2;
  auto f = faulty(twoRooms(), faults, 3);
  const MissionResult r = f->runFile(kTrees + "/explore_only.xml", 600.0);
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  ASSERT_GT(f->sim.faultCounts().frames_frozen, 10);
  // Each repeat at another pose is dropped (one while standing still is the truth again, and used).
  const int frozen = f->sim.faultCounts().frames_frozen, moved = f->sim.faultCounts().frames_frozen_moved;
  ASSERT_GT(moved, 10);
  EXPECT_LE(r.frames_repeated, frozen);
  EXPECT_GE(r.frames_repeated, moved * 3 / 4);
  EXPECT_TRUE(f->sim.collisions().empty());
  EXPECT_GE(f->sim.coverage().fraction(), 0.97 * cleanCoverage("/explore_only.xml")) << f->eventsText();
}

TEST(FaultyMission, TheCamerasFalsePositivesNeverBecomeTrolleys) {
  hw::sim::FaultOptions faults;
  faults.camera_false_positive = 0.05;  // one a second at 20 frames a second
  auto f = faulty(oneRoom({{6.5, 2.0, 0.0}}, 12.0, 6.0), faults, 3);
  const MissionResult r = f->runFile(kTrees + "/find_and_fetch.xml", 600.0);
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  EXPECT_GT(f->sim.faultCounts().false_positives, 10);
  // The one real trolley is known, and collected; no phantom is.
  EXPECT_EQ(f->ctx.trolleys.trolleys().size(), 1u) << f->eventsText();
  EXPECT_EQ(f->sim.collectedCount(), 1);
}

/// Of the map cells within 0.3 m of where `walked` says people were — out
/// to `range` of `from`, more than 0.6 m from every solid and more than 1 m
/// from the people now — how many the map holds occupied (band layer or
/// obstacle layer): what the people left behind. `*cells` the cells counted.
int ghosts(const world_model::HybridMap& map, const std::vector<Vec2>& walked, const hw::sim::Simulator& sim,
           const Vec2& from, double range, int* cells) {
  int n = 0;
  *cells = 0;
  const OccupancyGrid2D& band = map.band;
  for (int y = 0; y < band.height; ++y)
    for (int x = 0; x < band.width; ++x) {
      const Vec2 c = band.center(x, y);
      if ((c - from).norm() > range) continue;
      bool near_walk = false, near_now = false, near_solid = false;
      for (const Vec2& w : walked) near_walk = near_walk || (w - c).norm() < 0.3;
      if (!near_walk) continue;
      for (const hw::sim::Person& p : sim.people()) near_now = near_now || (p.position - c).norm() < 1.0;
      for (const hw::sim::Prism& s : sim.world().solids)
        near_solid =
            near_solid || distanceToPolygonBoundary(s.footprint(), c) < 0.6 || pointInPolygon(s.footprint(), c);
      if (near_now || near_solid) continue;
      ++*cells;
      n += band.cells[static_cast<size_t>(y) * band.width + x] == Cell::kOccupied ||
           world_model::clearanceTo(map.obstacle_layer, c, 1.0) <= 0.0;
    }
  return n;
}

TEST(FaultyMission, PeopleWalkingPastLeaveNoGhostInTheMap) {
  // Two people walk about a 14 m x 8 m room for a minute while the robot
  // stands and maps. Where they walked, within 8 m of the robot (its
  // LiDAR's 10 m less the room to see past them), the map holds nothing
  // once they have gone on: their returns were cleared by the beams that
  // passed there after them (the band layer's misses, the obstacle layer's
  // pruning).
  hw::sim::FaultOptions faults;
  faults.people = 2;
  auto f = faulty(oneRoom({}, 14.0, 8.0), faults, 2);
  std::vector<Vec2> walked;
  for (int i = 0; i < 600; ++i) {  // 60 s
    f->look(0.1);
    for (const hw::sim::Person& p : f->sim.people()) walked.push_back(p.position);
  }
  int cells = 0;
  const int left = ghosts(f->ctx.mapper.map(), walked, f->sim, f->sim.pose().position(), 8.0, &cells);
  ASSERT_GT(cells, 500) << "the people hardly walked near the robot: pick another seed";
  EXPECT_LE(left, cells / 100) << left << " of " << cells << " cells people walked over are still occupied";
}

// Three people walk about the west end of a 30 m hall for a minute while
// the robot maps there; then it drives 24 m east and stays. What
// they left where the LiDAR then cannot see (more than 10 m away, or in
// each other's shadow when they moved on) the map forgets once nothing has
// hit it for occupancy.forget_moved_after (20 s); without forgetting it
// holds some for ever (office seed 1's dock, walled in by people who had
// walked there while the robot was 14 m away).
TEST(FaultyMission, WhatPeopleLeftWhereTheLidarCannotSeeIsForgotten) {
  int kept[2] = {0, 0};
  for (const int forgetting : {1, 0}) {
    SCOPED_TRACE(forgetting);
    hw::sim::FaultOptions faults;
    faults.people = 3;
    world_model::WorldModelOptions wm;
    wm.occupancy.forget_moved_after = forgetting ? 20.0 : 0.0;
    MissionFixture f(oneRoom({}, 30.0, 8.0), skills::SkillsOptions{}, 2, true, wm, faults);
    std::vector<Vec2> walked;
    for (int i = 0; i < 600; ++i) {  // 60 s
      f.look(0.1);
      for (const hw::sim::Person& p : f.sim.people())
        if (p.position.x() < 15.0) walked.push_back(p.position);
    }
    const MissionResult r = f.run(R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
        <NavigateToPose goal="10.0;4.0;0.0" radius="1.0"/><NavigateToPose goal="18.0;4.0;0.0" radius="1.0"/>
        <NavigateToPose goal="25.5;4.0;0.0" radius="1.5"/><Sleep msec="40000"/></Sequence></BehaviorTree></root>)",
                                  400.0);
    ASSERT_EQ(r.outcome, "incomplete") << f.eventsText();  // the tree succeeded; the hall is not all explored
    ASSERT_GT(f.sim.pose().x, 24.0);
    int cells = 0;
    kept[forgetting] = ghosts(f.ctx.mapper.map(), walked, f.sim, {7.5, 4.0}, 7.5, &cells);
    ASSERT_GT(cells, 500) << "the people hardly walked in the west end: pick another seed";
    if (forgetting) {
      EXPECT_LE(kept[1], cells / 100) << kept[1] << " of " << cells << " cells still occupied";
    }
  }
  EXPECT_GT(kept[0], kept[1] + 3) << "without forgetting, no more ghosts: the test shows nothing";
}

TEST(FaultyMission, AmongPeopleTheRobotStopsForThemAndTouchesNoOne) {
  hw::sim::FaultOptions faults;
  faults.people = 3;
  auto f = faulty(oneRoom({}, 14.0, 8.0), faults, 3);
  const MissionResult r = f->runFile(kTrees + "/explore_only.xml", 900.0);
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  EXPECT_TRUE(f->sim.collisions().empty()) << f->eventsText();
  EXPECT_GT(r.safety_stops + static_cast<int>(f->sim.faultCounts().person_waits), 0)
      << "nobody came near: pick another seed";
  EXPECT_GE(f->sim.coverage().fraction(), 0.95) << f->eventsText();
}

TEST(FaultyMission, ATrolleyMovedAfterItWasSeenIsMarkedGoneAndCollectedWhereItIs) {
  // Two trolleys in one long room: half a second after
  // the camera first saw one, someone moves it elsewhere.
  hw::sim::FaultOptions faults;
  faults.trolleys_moved = 1;
  faults.move_delay = 0.5;
  auto f = faulty(oneRoom({{4.0, 2.0, 0.0}, {6.5, 5.0, 0.0}}, 14.0, 7.0), faults, 1);
  const MissionResult r = f->runFile(kTrees + "/find_and_fetch.xml", 900.0);
  ASSERT_EQ(f->sim.faultCounts().moves.size(), 1u) << "nothing moved with this seed: pick another\n" << f->eventsText();
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  EXPECT_EQ(f->sim.collectedCount(), 2) << f->eventsText();
  int gone = 0;
  for (const skills::KnownTrolley& k : f->ctx.trolleys.trolleys())
    gone += k.state == skills::KnownTrolley::State::kGone;
  EXPECT_EQ(gone, 1) << f->eventsText();
  EXPECT_NE(f->eventsText().find("gone: not at"), std::string::npos) << f->eventsText();
  EXPECT_TRUE(f->sim.collisions().empty());
}

// Four trolleys the mission has seen, in clear view of the camera, which
// detects none of them for three seconds: one where the LiDAR still sees
// something (a low box the camera does not take for a trolley: a trolley it
// misses), one on empty floor that the LiDAR saw while the camera did
// (moved), one on empty floor the LiDAR never saw though the camera saw it
// near (a false detection), one the camera saw only from afar (moved, for
// all the LiDAR knows). The last three are gone; the third says why it may
// not have been a trolley (the search for moved trolleys skips it).
TEST(FaultyMission, TheLidarTellsATrolleyMissedAMovedOneAndAFalseDetectionApart) {
  const std::string kStand =
      R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sleep msec="3000"/></BehaviorTree></root>)";
  hw::sim::Prism box;
  box.center = {5.0, 3.8};
  box.half_extent = {0.3, 0.25};
  box.z_max = 0.6;
  auto world = [&] {
    hw::sim::World w = oneRoom({}, 9.0, 6.0, Pose2{1.5, 3.0, 0.0});
    w.solids.push_back(box);
    return w;
  };
  const std::vector<Pose2> seen{{5.0, 3.8, 0.0}, {5.0, 2.2, 0.0}, {6.0, 1.3, 0.0}, {4.2, 3.0, 0.0}};
  MissionFixture f(world());
  f.look(0.5);
  f.see(seen);
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 4u);
  f.ctx.trolleys.find(1)->lidar_seen = true;  // seen by the LiDAR before someone moved it
  // Trolley 2 the camera saw near (where the LiDAR's returns are dense):
  // its silence there says a false detection. Trolley 3 it saw only from
  // afar, where a trolley's rails can fall between the LiDAR's rows: gone
  // for all that, but not taken for a false detection (it is searched for).
  f.ctx.trolleys.find(2)->lidar_looked = true;
  f.run(kStand, 10.0);
  using State = skills::KnownTrolley::State;
  EXPECT_EQ(f.ctx.trolleys.find(0)->state, State::kSeen) << f.eventsText();
  for (int id : {1, 2, 3}) EXPECT_EQ(f.ctx.trolleys.find(id)->state, State::kGone) << id << "\n" << f.eventsText();
  EXPECT_EQ(f.ctx.trolleys.find(1)->reason.find("false detection"), std::string::npos) << f.eventsText();
  EXPECT_NE(f.ctx.trolleys.find(2)->reason.find("false detection"), std::string::npos) << f.eventsText();
  EXPECT_EQ(f.ctx.trolleys.find(3)->reason.find("false detection"), std::string::npos) << f.eventsText();
  EXPECT_TRUE(f.ctx.trolleys.corroborated(*f.ctx.trolleys.find(3)));
  EXPECT_FALSE(f.ctx.trolleys.corroborated(*f.ctx.trolleys.find(2)));
  // The camera alone (gone_returns 0) takes all three for gone.
  skills::SkillsOptions camera_only;
  camera_only.manipulation.gone_returns = 0;
  MissionFixture g(world(), camera_only);
  g.look(0.5);
  g.see(seen);
  g.run(kStand, 10.0);
  for (const skills::KnownTrolley& k : g.ctx.trolleys.trolleys()) EXPECT_EQ(k.state, State::kGone) << g.eventsText();
}

// A trolley the camera sees 3.5 m ahead, its near end 3.8 m from the
// LiDAR: the LiDAR vouches for it (lidar_seen), so that if it were moved it
// would be searched for, not taken for a false detection. Until stop 51
// the check read the safety guard's returns, which end 3 m out: every
// trolley moved within a few seconds of its first sighting from farther
// was taken for a false detection and never searched for (office seeds 2,
// 4, 6 and 8; on seed 6 it was not found again).
TEST(FaultyMission, TheLidarVouchesForATrolleyOutToTheCamerasRange) {
  MissionFixture f(oneRoom({{6.0, 3.0, 0.0}}, 9.0, 6.0));
  f.run(R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sleep msec="2000"/></BehaviorTree></root>)", 10.0);
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u) << f.eventsText();
  const skills::KnownTrolley& k = f.ctx.trolleys.trolleys().front();
  EXPECT_GT((k.pose.position() - f.sim.pose().position()).norm(), 3.4);
  EXPECT_TRUE(k.lidar_looked);
  EXPECT_TRUE(k.lidar_seen) << f.eventsText();
  EXPECT_TRUE(f.ctx.trolleys.corroborated(k));
}

TEST(FaultyMission, ADoorThatClosesLeavesTheRoomBehindItGivenUpNotRetriedForever) {
  // twoRooms with its door recorded; it closes at 2 s, before the robot
  // has been through (it has seen into the east room through it). The mission ends (not at its time limit) with the
  // east room's frontiers given up and nothing touched.
  hw::sim::World w = twoRooms(14.0, 8.0, 1.2);
  w.doors.push_back({{7.0, 3.4}, {7.0, 4.6}, 0.2, 2.1});
  hw::sim::FaultOptions faults;
  faults.door_close_time = 2.0;
  auto f = faulty(std::move(w), faults, 1);
  const MissionResult r = f->runFile(kTrees + "/explore_only.xml", 900.0);
  ASSERT_GE(f->sim.faultCounts().door_closed_at, 0.0) << f->sim.faultCounts().door_note;
  EXPECT_EQ(r.outcome, "complete") << f->eventsText();
  EXPECT_LT(r.sim_time, 600.0) << f->eventsText();
  EXPECT_TRUE(f->sim.collisions().empty());
  // The robot never got into the east room.
  for (const Pose2& p : f->sim.trajectory()) ASSERT_LT(p.x, 7.0) << f->eventsText();
}

}  // namespace
}  // namespace trolleybot::nodes
