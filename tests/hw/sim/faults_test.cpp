// sim.faults: each injected fault does what it says, reproducibly, and
// leaves a clean simulation untouched when off.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"
#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

using testing::boxRoom;

void drive(Simulator& sim, Command cmd, double seconds) {
  sim.command(cmd);
  const int n = static_cast<int>(seconds * sim.options().control_rate + 0.5);
  for (int i = 0; i < n; ++i) sim.step();
}

/// Options with a small LiDAR (these tests count frames, not points).
SimOptions small() {
  SimOptions o;
  o.lidar.rows = 8;
  o.lidar.cols = 64;
  return o;
}

World longRoom() {
  World w = boxRoom(60.0, 20.0);
  w.start = {3.0, 10.0, 0.0};
  return w;
}

World trolleyWorld() {
  World w = boxRoom(12.0, 6.0);
  w.trolleys.push_back({{6.0, 3.0, 0.0}});
  w.dock = {{10.5, 3.0, 0.0}, 1.2};
  return w;
}

/// The base pose that puts the gripper on the handle of the world's first trolley.
Pose2 graspPose(const World& w, const SimOptions& o) {
  const Pose2 h = TrolleyModel::handlePose(w.trolleys[0].pose);
  return {h.x - o.robot.gripper.offset * std::cos(h.yaw), h.y - o.robot.gripper.offset * std::sin(h.yaw), h.yaw};
}

TEST(SimFaults, OffByDefaultTheOdometryIsTheTruthAndEveryFrameArrives) {
  SimOptions o = small();
  EXPECT_FALSE(o.faults.any());
  Simulator sim(longRoom(), o, 3);
  int frames = 0;
  for (int i = 0; i < 200; ++i) {
    sim.command({1.0, 0.1});
    sim.step();
    const Pose2 p = sim.pose(), t = sim.baseState().pose;
    ASSERT_EQ(p.x, t.x);
    ASSERT_EQ(p.yaw, t.yaw);
    if (sim.pollScan()) ++frames;
  }
  EXPECT_EQ(frames, 101);  // 10 Hz for 10 s, and the one at the start
  EXPECT_EQ(sim.faultCounts().frames_dropped, 0);
}

TEST(SimFaults, OdometryDriftGrowsWithTheDistanceAndTheScansComeInItsFrame) {
  SimOptions o = small();
  o.faults.odometry_drift = 0.02;
  Simulator sim(longRoom(), o, 3);
  drive(sim, {1.5, 0.0}, 30.0);
  const Pose2 truth = sim.baseState().pose;
  const double driven = truth.x - 3.0;
  ASSERT_GT(driven, 40.0);
  // A 2 % scale error: 2 cm per metre, along the way.
  EXPECT_NEAR(sim.pose().x - 3.0, 1.02 * driven, 0.01);
  EXPECT_NEAR(sim.pose().y, truth.y, 1e-6);
  // The newest scan's sensor pose is the drifting one, not the truth.
  sim.step();
  sim.step();
  const std::optional<Scan> s = sim.pollScan();
  ASSERT_TRUE(s);
  EXPECT_GT(s->sensor_pose.x - sim.lidar().sensorPose(sim.baseState().pose).x, 0.5);
}

TEST(SimFaults, YawDriftTurnsTheReportedHeadingOnlyWhileMoving) {
  SimOptions o = small();
  o.faults.yaw_drift = 6.0;  // deg/min
  Simulator sim(longRoom(), o, 3);
  drive(sim, {0.0, 0.0}, 30.0);
  EXPECT_NEAR(sim.pose().yaw, sim.baseState().pose.yaw, 1e-9);  // standing still
  drive(sim, {1.0, 0.0}, 30.0);
  // 6 °/min for the ~29 s it moved (it accelerates for the first second).
  const double err = wrapAngle(sim.pose().yaw - sim.baseState().pose.yaw) * 180.0 / M_PI;
  EXPECT_GT(err, 2.8);
  EXPECT_LT(err, 3.05);
}

TEST(SimFaults, TheOdometryJumpsOnceAtItsTime) {
  SimOptions o = small();
  o.faults.jump_time = 2.0;
  o.faults.jump_distance = 0.7;
  o.faults.jump_yaw = 4.0;
  Simulator sim(longRoom(), o, 3);
  drive(sim, {0.0, 0.0}, 1.9);
  EXPECT_FALSE(sim.faultCounts().jumped);
  EXPECT_NEAR((sim.pose().position() - sim.baseState().pose.position()).norm(), 0.0, 1e-9);
  drive(sim, {0.0, 0.0}, 0.2);
  EXPECT_TRUE(sim.faultCounts().jumped);
  EXPECT_NEAR((sim.pose().position() - sim.baseState().pose.position()).norm(), 0.7, 1e-6);
  EXPECT_NEAR(std::abs(wrapAngle(sim.pose().yaw - sim.baseState().pose.yaw)), 4.0 * M_PI / 180.0, 1e-6);
  drive(sim, {0.0, 0.0}, 5.0);  // once
  EXPECT_NEAR((sim.pose().position() - sim.baseState().pose.position()).norm(), 0.7, 1e-6);
}

TEST(SimFaults, LidarBurstsLoseWholeStretchesOfFramesAndNothingIsSeenInThem) {
  SimOptions o = small();
  o.faults.lidar_burst_interval = 20.0;
  o.faults.lidar_burst_min = 0.5;
  o.faults.lidar_burst_max = 2.0;
  Simulator sim(longRoom(), o, 5);
  std::vector<double> stamps;
  for (int i = 0; i < 20 * 600; ++i) {  // 600 s
    sim.step();
    if (std::optional<Scan> s = sim.pollScan()) stamps.push_back(s->stamp);
  }
  const FaultCounts& f = sim.faultCounts();
  // About 600 / 21 bursts, each 0.5-2 s of lost frames.
  EXPECT_GT(f.bursts, 15);
  EXPECT_LT(f.bursts, 50);
  EXPECT_EQ(static_cast<int>(stamps.size()) + f.frames_dropped, 6001);  // and the one at the start
  double longest = 0.0;
  for (size_t i = 1; i < stamps.size(); ++i) longest = std::max(longest, stamps[i] - stamps[i - 1]);
  EXPECT_GT(longest, 1.0);
  EXPECT_LE(longest, 2.0 + 0.1 + 1e-6);
  // Reproducible: the same seed loses the same frames.
  Simulator again(longRoom(), o, 5);
  for (int i = 0; i < 20 * 600; ++i) again.step();
  EXPECT_EQ(again.faultCounts().frames_dropped, f.frames_dropped);
}

TEST(SimFaults, AFrozenDriverRepeatsThePreviousFrameWithANewStamp) {
  SimOptions o = small();
  o.faults.lidar_frozen_rate = 0.2;
  Simulator sim(longRoom(), o, 5);
  std::optional<Scan> previous;
  int repeats = 0, frames = 0;
  for (int i = 0; i < 2000; ++i) {
    sim.command({0.5, 0.0});
    sim.step();
    std::optional<Scan> s = sim.pollScan();
    if (!s) continue;
    ++frames;
    if (previous && s->range == previous->range) {
      ++repeats;
      EXPECT_GT(s->stamp, previous->stamp);
    }
    previous = s;
  }
  EXPECT_EQ(repeats, sim.faultCounts().frames_frozen);
  EXPECT_GT(repeats, frames / 10);
  EXPECT_LT(repeats, frames * 3 / 10);
}

TEST(SimFaults, TheCameraReportsTrolleysThatAreNotThere) {
  SimOptions o = small();
  o.faults.camera_false_positive = 0.1;
  World w = longRoom();
  Simulator sim(w, o, 5);
  int phantoms = 0;
  for (int i = 0; i < 1000; ++i) {
    for (const TrolleyDetection& d : sim.detections()) {
      ++phantoms;
      // In front of the camera, within its range, inside the room.
      EXPECT_LE(d.range, o.robot.camera.range);
      EXPECT_LE(std::abs(d.bearing), o.robot.camera.horizontal_fov / 2);
      EXPECT_GT(d.pose.x, 0.0);
      EXPECT_LT(d.pose.x, 60.0);
      EXPECT_GT(d.pose.y, 0.0);
      EXPECT_LT(d.pose.y, 20.0);
    }
    sim.step();
  }
  EXPECT_EQ(phantoms, sim.faultCounts().false_positives);
  EXPECT_GT(phantoms, 60);
  EXPECT_LT(phantoms, 140);
}

TEST(SimFaults, GraspsFailAtTheirRateWhenTheyWouldHaveHeld) {
  SimOptions o = small();
  o.faults.grasp_failure = 0.3;
  World w = trolleyWorld();
  w.start = graspPose(w, o);
  int failed = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    Simulator sim(w, o, seed);
    const GraspResult r = sim.grasp();
    if (!r.success) {
      ++failed;
      EXPECT_NE(r.reason.find("injected"), std::string::npos) << r.reason;
      EXPECT_FALSE(sim.holdingTrolley());
    }
  }
  EXPECT_GT(failed, 40);
  EXPECT_LT(failed, 80);
}

TEST(SimFaults, AHeldTrolleySlipsOutAndStaysOnTheFloorClearOfTheRobot) {
  SimOptions o = small();
  o.faults.slip_interval = 2.0;
  World w = trolleyWorld();
  w.start = graspPose(w, o);
  Simulator sim(w, o, 7);
  ASSERT_TRUE(sim.grasp().success);
  // Driving slowly towards the dock until it slips.
  Vec2 held_at{0.0, 0.0};
  sim.command({0.3, 0.0});
  for (int i = 0; i < 200 && sim.holdingTrolley(); ++i) {
    held_at = sim.trolleys()[0].pose.position();
    sim.step();
  }
  ASSERT_FALSE(sim.holdingTrolley()) << "no slip in 10 s with a mean of 2 s";
  EXPECT_EQ(sim.faultCounts().slips, 1);
  EXPECT_FALSE(sim.trolleys()[0].held);
  EXPECT_FALSE(sim.trolleys()[0].collected);
  // It rolled 0.6 m on (less the last step's move), clear of the robot.
  const Vec2 left = sim.trolleys()[0].pose.position();
  EXPECT_NEAR(left.x() - held_at.x(), 0.6, 0.03);
  EXPECT_NEAR(left.y(), held_at.y(), 1e-9);
  EXPECT_FALSE(sim.collidesAt(sim.baseState().pose));
  // And it stays there.
  drive(sim, {0.0, 0.0}, 1.0);
  EXPECT_EQ((sim.trolleys()[0].pose.position() - left).norm(), 0.0);
}

TEST(SimFaults, BadFaultOptionsAreRejectedWithTheKey) {
  SimOptions o = small();
  o.faults.lidar_burst_min = 3.0;
  o.faults.lidar_burst_max = 1.0;
  try {
    Simulator sim(longRoom(), o, 1);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lidar_burst_min"), std::string::npos) << e.what();
  }
  o = SimOptions();
  o.faults.grasp_failure = 1.5;
  try {
    Simulator sim(longRoom(), o, 1);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grasp_failure"), std::string::npos) << e.what();
  }
}

TEST(SimFaults, PeopleWalkAtTheirSpeedSeenByTheLidarAndWaitForTheRobot) {
  SimOptions o = small();
  o.lidar.rows = 16;
  o.lidar.cols = 256;
  o.faults.people = 3;
  Simulator sim(longRoom(), o, 4);
  ASSERT_EQ(sim.people().size(), 3u);
  const std::vector<Person> before = sim.people();
  int person_points = 0;
  double closest = 1e9;
  for (int i = 0; i < 20 * 60; ++i) {  // a minute, the robot standing
    sim.command({0.0, 0.0});
    sim.step();
    if (sim.pollScan() && sim.lastScan())
      for (PointClass c : sim.lastScan()->labels) person_points += c == PointClass::kPerson;
    for (const Person& p : sim.people()) {
      closest = std::min(closest, (p.position - sim.baseState().pose.position()).norm());
      EXPECT_GE(p.speed, o.faults.people_speed_min);
      EXPECT_LE(p.speed, o.faults.people_speed_max);
    }
  }
  double walked = 0.0;
  for (size_t i = 0; i < before.size(); ++i) walked += (sim.people()[i].position - before[i].position).norm();
  EXPECT_GT(walked, 10.0) << "they walk";
  EXPECT_GT(person_points, 0) << "the LiDAR sees them";
  EXPECT_TRUE(sim.collisions().empty()) << "nobody walks into the robot";
  EXPECT_GT(closest, Crowd::kRadius) << "nobody walks through it either";
  // Reproducible.
  Simulator again(longRoom(), o, 4);
  for (int i = 0; i < 20 * 60; ++i) {
    again.command({0.0, 0.0});
    again.step();
  }
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(again.people()[i].position, sim.people()[i].position);
}

// A person who arrived stands with no path; the state saved then must load
// (it did not: its next waypoint still counted the old path's, and a
// mission with people killed at such a moment could not resume).
TEST(SimFaults, ACrowdSavedAtAnyMomentLoadsAgain) {
  SimOptions o = small();
  o.lidar.rows = 16;
  o.lidar.cols = 256;
  o.faults.people = 3;
  Simulator a(longRoom(), o, 4), b(longRoom(), o, 4);
  int standing = 0;
  for (int i = 0; i < 20 * 180; ++i) {  // three minutes, the robot standing
    a.command({0.0, 0.0});
    a.step();
    a.pollScan();
    if (i % 10) continue;
    for (const Person& p : a.people()) standing += p.path.empty();
    ArchiveWriter out("simulator", 1);
    a.saveState(out);
    ArchiveReader in(out.finish(), "sim.bin", "simulator", 1);
    ASSERT_NO_THROW(b.loadState(in)) << "at " << a.clock().now() << " s";
    for (size_t k = 0; k < a.people().size(); ++k) ASSERT_EQ(b.people()[k].position, a.people()[k].position);
  }
  EXPECT_GT(standing, 0) << "someone arrived and stood in the three minutes";
}

TEST(SimFaults, PeopleWalkAroundStandingTrolleysAndOutOfOneLeftOverThem) {
  // A row of trolleys across a hall that people cross, where the routes do
  // not know them (a trolley someone moved, or one put down: routes are
  // planned on the world as it was built). Someone who stood in a trolley
  // would be inside the basket of one the robot then picks up, and be
  // mapped as an obstacle in its load for ever (office seed 10 with every
  // fault, before this).
  std::vector<Polygon2> row;
  for (double y = 2.0; y <= 18.0; y += 2.0) row.push_back(TrolleyModel::footprint({30.0, y, M_PI / 2}));
  FaultOptions f;
  f.people = 5;
  Crowd crowd(longRoom(), f, 7, {{3.0, 10.0}});
  double nearest = 1e9;
  int crossings = 0;
  std::vector<bool> east;
  for (const Person& p : crowd.people()) east.push_back(p.position.x() > 30.0);
  for (int i = 0; i < 20 * 240; ++i) {
    crowd.step(i * 0.05, 0.05, {}, row);
    for (size_t k = 0; k < crowd.people().size(); ++k) {
      const Vec2 at = crowd.people()[k].position;
      for (const Polygon2& t : row)
        nearest = std::min(nearest, pointInPolygon(t, at) ? 0.0 : distanceToPolygonBoundary(t, at));
      if ((at.x() > 30.0) != east[k]) {
        ++crossings;
        east[k] = at.x() > 30.0;
      }
    }
  }
  EXPECT_GE(nearest, Crowd::kRadius - 1e-9) << "somebody walked into a trolley";
  EXPECT_GT(crossings, 5) << "they still cross the hall between the trolleys";

  // A trolley put down over someone: they step out of it within two seconds.
  FaultOptions one;
  one.people = 1;
  Crowd alone(longRoom(), one, 3, {{3.0, 10.0}});
  const Vec2 at = alone.people()[0].position;
  const Polygon2 over = TrolleyModel::footprint({at.x(), at.y(), 0.0});
  for (int i = 0; i < 40; ++i) alone.step(i * 0.05, 0.05, {}, {over});
  const Vec2 now = alone.people()[0].position;
  EXPECT_FALSE(pointInPolygon(over, now)) << now.transpose();
  EXPECT_GE(distanceToPolygonBoundary(over, now), Crowd::kRadius - 1e-9);
}

TEST(SimFaults, SomeoneWhoGivesWayToTheRobotWalksOffTheOtherWay) {
  // A corridor the robot stands across (office seed 4 with every fault: a
  // person who waited behind the robot turned to goal after goal past it,
  // stayed in the way, and the robot could not back up for 180 s).
  World w = boxRoom(40.0, 3.0);
  w.start = {2.0, 1.5, 0.0};
  const std::vector<Polygon2> robot{rectanglePolygon({19.5, 0.0}, {20.5, 3.0})};
  FaultOptions f;
  f.people = 3;
  Crowd crowd(w, f, 5, {{2.0, 1.5}});
  int near = 0, steps = 0;
  for (int i = 0; i < 20 * 120; ++i) {
    crowd.step(i * 0.05, 0.05, robot);
    for (const Person& p : crowd.people()) {
      ++steps;
      near += std::abs(p.position.x() - 20.0) < 1.5;
    }
  }
  const double share = static_cast<double>(near) / steps;
  // 0.127 of the time within 1.5 m of it; 0.204 when a new goal after
  // giving way is any goal (deterministic: this seed).
  EXPECT_LT(share, 0.16) << "people stay by a robot that stands in their way";
}

TEST(SimFaults, ADoorClosesOnceBlockingTheDoorwayButNeverTheRobotsWayToTheDock) {
  // A 12 m x 6 m room split at x = 6 by a wall with a 1.2 m doorway.
  World w = boxRoom(12.0, 6.0);
  w.solids.push_back(Prism::wall({6.0, 0.0}, {6.0, 2.4}, 0.2));
  w.solids.push_back(Prism::wall({6.0, 3.6}, {6.0, 6.0}, 0.2));
  w.doors.push_back({{6.0, 2.4}, {6.0, 3.6}, 0.2, 2.1});
  w.trolleys.push_back({{9.0, 3.0, 0.0}});
  w.start = {1.5, 3.0, 0.0};
  w.dock = {{1.5, 5.0, 0.0}, 0.8};
  SimOptions o = small();
  o.faults.door_close_time = 1.0;
  Simulator sim(w, o, 1);
  EXPECT_FALSE(sim.collidesAt({6.0, 3.0, 0.0}));
  drive(sim, {0.0, 0.0}, 1.5);
  ASSERT_GE(sim.faultCounts().door_closed_at, 1.0);
  EXPECT_EQ(sim.faultCounts().door, 0);
  EXPECT_TRUE(sim.collidesAt({6.0, 3.0, 0.0})) << "the doorway is shut";
  EXPECT_EQ(sim.faultCounts().trolleys_cut_off, std::vector<int>{0});
  // The dock's side is the robot's: a door the robot is beside does not close.
  World beside = w;
  beside.start = {5.0, 3.0, 0.0};
  Simulator near(beside, o, 1);
  drive(near, {0.0, 0.0}, 1.5);
  EXPECT_LT(near.faultCounts().door_closed_at, 0.0);
  EXPECT_FALSE(near.faultCounts().door_note.empty());
  // A world without doorways cannot have one close: said where it is loaded.
  World none = boxRoom(12.0, 6.0);
  EXPECT_THROW(Simulator(none, o, 1), InputError);
}

TEST(SimFaults, ATrolleySeenIsMovedOnceToOpenFloorTheRobotCanReach) {
  World w = boxRoom(16.0, 8.0);
  w.start = {1.5, 4.0, 0.0};
  w.trolleys.push_back({{6.0, 4.0, 0.0}});
  w.dock = {{1.5, 6.5, 0.0}, 0.8};
  SimOptions o = small();
  o.faults.trolleys_moved = 1;
  o.faults.move_delay = 2.0;
  Simulator sim(w, o, 3);
  ASSERT_FALSE(sim.detections().empty()) << "the camera sees it from the start";
  drive(sim, {0.0, 0.0}, 1.0);
  EXPECT_TRUE(sim.faultCounts().moves.empty()) << "not before move_delay";
  drive(sim, {0.0, 0.0}, 2.0);
  ASSERT_EQ(sim.faultCounts().moves.size(), 1u);
  const FaultCounts::Move& m = sim.faultCounts().moves[0];
  const double d = (m.to.position() - m.from.position()).norm();
  EXPECT_GE(d, 3.0);
  EXPECT_LE(d, 12.0);
  EXPECT_EQ(sim.trolleys()[0].pose.position(), m.to.position());
  EXPECT_EQ(trolleyPlacementProblem(sim.world(), m.to), "");
  drive(sim, {0.0, 0.0}, 10.0);
  EXPECT_EQ(sim.faultCounts().moves.size(), 1u) << "once";
}

bool samePose(const Pose2& p, const Pose2& q) { return p.x == q.x && p.y == q.y && p.yaw == q.yaw; }

// The journal's simulator state: a simulator loaded from another's saved
// state (same world, options and seed) continues exactly as that one does —
// the same poses, odometry, scans, detections, people and fault counts —
// with every fault on, a door already closed and a trolley held.
TEST(SimState, ALoadedSimulatorContinuesAsTheSavedOneWould) {
  World w = boxRoom(12.0, 6.0);
  w.solids.push_back(Prism::wall({6.0, 0.0}, {6.0, 2.4}, 0.2));
  w.solids.push_back(Prism::wall({6.0, 3.6}, {6.0, 6.0}, 0.2));
  w.doors.push_back({{6.0, 2.4}, {6.0, 3.6}, 0.2, 2.1});
  w.trolleys.push_back({{3.0, 3.0, 0.0}});
  w.trolleys.push_back({{9.0, 3.0, 0.0}});
  w.start = {1.5, 3.0, 0.0};
  w.dock = {{1.5, 5.0, 0.0}, 0.8};
  SimOptions o = small();
  o.faults.people = 2;
  o.faults.odometry_drift = 0.02;
  o.faults.yaw_drift = 1.0;
  o.faults.lidar_burst_interval = 1.0;
  o.faults.camera_false_positive = 0.2;
  o.faults.door_close_time = 0.5;
  o.faults.slip_interval = 5.0;
  o.camera.miss_rate = 0.1;
  Simulator a(w, o, 9);
  // The robot stands with the first trolley in its gripper (placed there).
  ASSERT_TRUE(a.stepTo(graspPose(w, o)));
  ASSERT_TRUE(a.grasp().success);
  auto period = [](Simulator& s, int i) {
    s.command({0.3 * std::sin(0.05 * i), 0.2});
    s.step();
    std::optional<Scan> scan = s.pollScan();
    return std::make_pair(scan, s.detections());
  };
  for (int i = 0; i < 40; ++i) period(a, i);
  ASSERT_GE(a.faultCounts().door_closed_at, 0.0);
  ASSERT_TRUE(a.holdingTrolley());
  ArchiveWriter out("simulator", 1);
  a.saveState(out);
  const std::string saved = out.finish();

  Simulator b(w, o, 9);
  ArchiveReader in(saved, "sim.bin", "simulator", 1);
  b.loadState(in);
  in.end();
  EXPECT_EQ(b.clock().now(), a.clock().now());
  EXPECT_TRUE(b.holdingTrolley());
  EXPECT_TRUE(b.collidesAt({6.0, 3.0, 0.0})) << "the door is closed in the loaded world too";
  int scans = 0, detections = 0;
  for (int i = 40; i < 140; ++i) {
    const auto [sa, da] = period(a, i);
    const auto [sb, db] = period(b, i);
    ASSERT_TRUE(samePose(a.pose(), b.pose())) << "step " << i;
    ASSERT_TRUE(samePose(a.baseState().pose, b.baseState().pose)) << "step " << i;
    ASSERT_EQ(sa.has_value(), sb.has_value()) << "step " << i;
    if (sa) {
      ++scans;
      EXPECT_EQ(sa->range, sb->range) << "step " << i;
    }
    ASSERT_EQ(da.size(), db.size()) << "step " << i;
    for (size_t k = 0; k < da.size(); ++k) EXPECT_TRUE(samePose(da[k].pose, db[k].pose));
    detections += static_cast<int>(da.size());
    ASSERT_EQ(a.people().size(), b.people().size());
    for (size_t k = 0; k < a.people().size(); ++k) ASSERT_EQ(a.people()[k].position, b.people()[k].position);
  }
  EXPECT_GT(scans, 10);
  EXPECT_GT(detections, 0);
  EXPECT_EQ(a.holdingTrolley(), b.holdingTrolley());
  EXPECT_EQ(a.coverage().fraction(), b.coverage().fraction());
  EXPECT_EQ(a.faultCounts().frames_dropped, b.faultCounts().frames_dropped);
  EXPECT_EQ(a.faultCounts().false_positives, b.faultCounts().false_positives);
  EXPECT_EQ(a.faultCounts().slips, b.faultCounts().slips);
  EXPECT_EQ(a.trajectory().size(), b.trajectory().size());

  // Into another simulator it does not fit: said, with the field.
  Simulator other(w, o, 10);
  ArchiveReader again(saved, "sim.bin", "simulator", 1);
  try {
    other.loadState(again);
    FAIL() << "a state saved with another seed was loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trolleybot::hw::sim
