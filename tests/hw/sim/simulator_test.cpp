#include "hw/sim/simulator.h"

#include <gtest/gtest.h>

#include "common/errors.h"

#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"
#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

using testing::boxRoom;

SimOptions quiet() {
  SimOptions o;
  o.lidar.range_noise = 0.0;
  o.camera.position_noise = 0.0;
  o.camera.heading_noise = 0.0;
  return o;
}

void drive(Simulator& sim, Command cmd, double seconds) {
  sim.command(cmd);
  const int n = static_cast<int>(seconds * sim.options().control_rate + 0.5);
  for (int i = 0; i < n; ++i) sim.step();
}

TEST(Simulator, StopsAtContactAndNeverPassesThroughAWall) {
  World w = boxRoom(10.0, 6.0);
  w.start = {2.0, 3.0, 0.0};
  Simulator sim(w, quiet(), 1);
  drive(sim, {1.5, 0.0}, 15.0);
  ASSERT_EQ(sim.collisions().size(), 1u);
  EXPECT_EQ(sim.collisions()[0].with, PointClass::kWall);
  // Front bumper (0.95 m ahead of the rear axle) stops within 2 cm of the wall face at x = 9.9.
  const double front = sim.pose().x + sim.options().robot.base.front_overhang;
  EXPECT_LE(front, 9.9);
  EXPECT_GT(front, 9.88);
  EXPECT_DOUBLE_EQ(sim.speed(), 0.0);
  for (const auto& p : sim.trajectory()) EXPECT_LE(p.x + sim.options().robot.base.front_overhang, 9.9);
  // Reversing away works and is not a new collision.
  drive(sim, {-0.5, 0.0}, 2.0);
  EXPECT_LT(sim.pose().x + sim.options().robot.base.front_overhang, 9.5);
  EXPECT_EQ(sim.collisions().size(), 1u);
}

TEST(Simulator, BicycleTurnsOnItsKinematicRadius) {
  World w = boxRoom(30.0, 30.0);
  w.start = {15.0, 12.0, 0.0};
  Simulator sim(w, quiet(), 1);
  const double steer = 0.4;
  drive(sim, {1.0, steer}, 4.0);  // reach speed and steering angle
  const Pose2 a = sim.pose();
  drive(sim, {1.0, steer}, 3.0);
  const Pose2 b = sim.pose();
  // Yaw rate v·tan(δ)/L at a steady 1 m/s.
  const double expected = 1.0 * std::tan(steer) / sim.options().robot.base.wheelbase * 3.0;
  EXPECT_NEAR(wrapAngle(b.yaw - a.yaw), wrapAngle(expected), 0.01);
  EXPECT_NEAR(sim.speed(), 1.0, 1e-9);
}

TEST(Simulator, SpeedAndAccelerationLimits) {
  World w = boxRoom(60.0, 10.0);
  w.start = {2.0, 5.0, 0.0};
  Simulator sim(w, quiet(), 1);
  drive(sim, {5.0, 0.0}, 0.5);
  EXPECT_NEAR(sim.speed(), 0.5, 1e-9);  // 1 m/s² for 0.5 s
  drive(sim, {5.0, 0.0}, 3.0);
  EXPECT_NEAR(sim.speed(), 1.5, 1e-9);  // capped at the paper's 1.5 m/s
}

/// A world with one trolley at (6, 3) heading +x, handle towards the start.
World trolleyWorld() {
  World w = boxRoom(12.0, 6.0);
  w.trolleys.push_back({{6.0, 3.0, 0.0}});
  w.dock = {{10.5, 3.0, 0.0}, 1.2};
  return w;
}

/// The base pose that puts the gripper at `offset` from the handle, heading `yaw_error` off.
Pose2 graspPose(const World& w, const SimOptions& o, double offset, double yaw_error) {
  const Pose2 h = TrolleyModel::handlePose(w.trolleys[0].pose);
  const double yaw = h.yaw + yaw_error;
  const Vec2 g = h.position() - Vec2(offset, 0.0);
  return {g.x() - o.robot.gripper.offset * std::cos(yaw), g.y() - o.robot.gripper.offset * std::sin(yaw), yaw};
}

TEST(Simulator, GraspNeedsPositionAndHeadingWithinTolerance) {
  const SimOptions o = quiet();
  for (const auto& [offset, yaw_err, ok] : std::vector<std::tuple<double, double, bool>>{
           {0.0, 0.0, true}, {0.10, 0.0, true}, {0.25, 0.0, false}, {0.0, 0.1, true}, {0.10, 0.3, false}}) {
    World w = trolleyWorld();
    w.start = graspPose(w, o, offset, yaw_err);
    Simulator sim(w, o, 1);
    const GraspResult r = sim.grasp();
    EXPECT_EQ(r.success, ok) << "offset " << offset << " yaw " << yaw_err << ": " << r.reason;
    EXPECT_EQ(sim.holdingTrolley(), ok);
  }
}

TEST(Simulator, GraspedTrolleyMovesWithTheRobotAndCountsAtTheDock) {
  const SimOptions o = quiet();
  World w = trolleyWorld();
  w.start = graspPose(w, o, 0.0, 0.0);
  Simulator sim(w, o, 1);
  ASSERT_TRUE(sim.grasp().success);
  const Vec2 rel0 = sim.pose().inverseTransform(sim.trolleys()[0].pose.position());
  // Drive towards the dock: the trolley keeps its place in front of the gripper.
  drive(sim, {0.8, 0.0}, 3.0);
  const Vec2 rel1 = sim.pose().inverseTransform(sim.trolleys()[0].pose.position());
  EXPECT_NEAR((rel1 - rel0).norm(), 0.0, 1e-9);
  EXPECT_GT(sim.trolleys()[0].pose.x, 7.5);
  // The footprint grew: the trolley's nose hits the end wall although the
  // robot's own front is still far from it.
  drive(sim, {0.8, 0.0}, 10.0);
  ASSERT_FALSE(sim.collisions().empty());
  const double trolley_nose = sim.trolleys()[0].pose.x + TrolleyModel::kLength / 2;
  EXPECT_NEAR(trolley_nose, 11.9, 0.03);
  EXPECT_LT(sim.pose().x + o.robot.base.front_overhang, trolley_nose - TrolleyModel::kLength);
  ASSERT_TRUE(sim.release());
  EXPECT_EQ(sim.collectedCount(), 1);
  EXPECT_FALSE(sim.holdingTrolley());
  EXPECT_FALSE(sim.release());
}

TEST(Simulator, ReleaseAwayFromTheDockLeavesTheTrolleyOnTheFloor) {
  const SimOptions o = quiet();
  World w = trolleyWorld();
  w.start = graspPose(w, o, 0.0, 0.0);
  Simulator sim(w, o, 1);
  ASSERT_TRUE(sim.grasp().success);
  drive(sim, {0.5, 0.0}, 1.0);
  ASSERT_TRUE(sim.release());
  EXPECT_EQ(sim.collectedCount(), 0);
  // It is an obstacle again: driving on bumps into it.
  drive(sim, {0.5, 0.0}, 2.0);
  ASSERT_FALSE(sim.collisions().empty());
  EXPECT_EQ(sim.collisions().back().with, PointClass::kTrolley);
}

TEST(Simulator, CameraSeesTrolleysInItsFrustumWithLineOfSight) {
  const SimOptions o = quiet();
  World w = boxRoom(12.0, 8.0);
  w.trolleys.push_back({{6.0, 4.0, 0.0}});
  w.start = {1.5, 4.0, 0.0};  // camera at 2.45, trolley 3.55 m ahead
  {
    Simulator sim(w, o, 1);
    const auto d = sim.detections();
    ASSERT_EQ(d.size(), 1u);
    EXPECT_NEAR(d[0].pose.x, 6.0, 1e-9);
    EXPECT_NEAR(d[0].range, 3.55, 1e-6);
  }
  {
    World turned = w;
    turned.start.yaw = M_PI / 2;  // looking away
    Simulator sim(turned, o, 1);
    EXPECT_TRUE(sim.detections().empty());
  }
  {
    World blocked = w;  // a tall cabinet between robot and trolley
    blocked.solids.push_back(Prism::box({4.0, 4.0}, {0.4, 1.5}, 0.0, 0.0, 2.0, PointClass::kObstacle));
    Simulator sim(blocked, o, 1);
    EXPECT_TRUE(sim.detections().empty());
  }
  {
    World far = w;
    far.start = {-10.0, 4.0, 0.0};
    far.solids.clear();
    far.solids.push_back(Prism::box({20.0, 20.0}, {0.2, 0.2}, 0.0, 0.0, 1.0, PointClass::kObstacle));
    far.fitBounds();
    Simulator sim(far, o, 1);  // 15 m away: beyond the 5 m range
    EXPECT_TRUE(sim.detections().empty());
  }
  {
    SimOptions miss = o;
    miss.camera.miss_rate = 1.0;
    Simulator sim(w, miss, 1);
    EXPECT_TRUE(sim.detections().empty());
  }
}

TEST(Simulator, TheDocksMarkerIsSeenInViewOverAHeldTrolleyAndNotThroughAWall) {
  const SimOptions o = quiet();
  World w = trolleyWorld();
  w.start = graspPose(w, o, 0.0, 0.0);  // the dock 4.9 m ahead, the trolley between
  {
    Simulator sim(w, o, 1);
    ASSERT_TRUE(sim.grasp().success);
    const std::optional<DockSighting> s = sim.dockSighting();
    ASSERT_TRUE(s) << "the 2.5 m marker is seen over (and through) the held trolley's basket";
    const Pose2 truth = sim.baseState().pose.inverse().compose(w.dock.pose);
    EXPECT_NEAR(s->dock_in_base.x, truth.x, 1e-9);
    EXPECT_NEAR(s->dock_in_base.y, truth.y, 1e-9);
    EXPECT_NEAR(wrapAngle(s->dock_in_base.yaw - truth.yaw), 0.0, 1e-9);
    EXPECT_NEAR(s->range, (w.dock.pose.position() - sim.gripperPoint()).norm(), 1e-9);
  }
  {
    World cabinet = w;  // a cabinet 2 m high just ahead of the held trolley hides the plate
    cabinet.solids.push_back(Prism::box({7.6, 3.0}, {0.4, 1.0}, 0.0, 0.0, 2.0, PointClass::kObstacle));
    Simulator sim(cabinet, o, 1);
    ASSERT_TRUE(sim.grasp().success);
    EXPECT_FALSE(sim.dockSighting());
  }
  {
    SimOptions none = o;
    none.camera.dock_marker_height = 0.0;
    Simulator sim(w, none, 1);
    EXPECT_FALSE(sim.dockSighting());
  }
  {
    SimOptions near = o;
    near.camera.dock_marker_range = 4.0;
    Simulator sim(w, near, 1);
    EXPECT_FALSE(sim.dockSighting());
  }
  {
    World turned = w;
    turned.start.yaw += M_PI / 2;
    Simulator sim(turned, o, 1);
    EXPECT_FALSE(sim.dockSighting());
  }
  {
    World walled = w;  // a wall to the ceiling between the trolley and the dock
    walled.solids.push_back(Prism::wall({8.5, 0.0}, {8.5, 6.0}, 0.2));
    Simulator sim(walled, o, 1);
    EXPECT_FALSE(sim.dockSighting());
  }
  {
    // With the camera's noise: about the truth, and the same for the same seed and step.
    SimOptions noisy = o;
    noisy.camera.position_noise = 0.03;
    noisy.camera.heading_noise = 0.03;
    Simulator a(w, noisy, 7), b(w, noisy, 7);
    ASSERT_TRUE(a.grasp().success && b.grasp().success);  // else the standing trolley hides the plate
    const Pose2 truth = a.baseState().pose.inverse().compose(w.dock.pose);
    double sum = 0.0;
    for (int i = 0; i < 40; ++i) {
      const std::optional<DockSighting> sa = a.dockSighting(), sb = b.dockSighting();
      ASSERT_TRUE(sa && sb);
      EXPECT_EQ(sa->dock_in_base.x, sb->dock_in_base.x);
      sum += (sa->dock_in_base.position() - truth.position()).norm();
      a.step();
      b.step();
    }
    EXPECT_GT(sum / 40, 0.005);
    EXPECT_LT(sum / 40, 0.1);
  }
}

TEST(Simulator, SameSeedAndCommandsGiveIdenticalScansAndTrajectory) {
  const World w = loadWorld("gen:office?seed=3&trolleys=4");
  SimOptions o;
  o.lidar.dropout = 0.01;
  auto run = [&](uint64_t seed) {
    Simulator sim(w, o, seed);
    std::vector<std::vector<float>> scans;
    for (int i = 0; i < 60; ++i) {
      sim.command({1.0, 0.3 * std::sin(0.1 * i)});
      sim.step();
      if (auto s = sim.pollScan()) scans.push_back(s->range);
    }
    return std::make_pair(sim.trajectory(), scans);
  };
  const auto a = run(5), b = run(5), c = run(6);
  ASSERT_EQ(a.first.size(), b.first.size());
  for (size_t i = 0; i < a.first.size(); ++i) {
    EXPECT_EQ(a.first[i].x, b.first[i].x);
    EXPECT_EQ(a.first[i].yaw, b.first[i].yaw);
  }
  ASSERT_EQ(a.second.size(), 31u);  // 10 Hz over 3 s, plus the initial scan
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.second, c.second);
}

TEST(Simulator, StartPoseInsideAnObstacleIsRejected) {
  World w = boxRoom(10.0, 6.0);
  w.start = {0.1, 3.0, 0.0};
  EXPECT_THROW(Simulator(w, SimOptions{}, 1), trolleybot::InputError);
  SimOptions bad;
  bad.lidar.rows = 1;
  EXPECT_THROW(Simulator(boxRoom(10.0, 6.0), bad, 1), trolleybot::InputError);
}

}  // namespace
}  // namespace trolleybot::hw::sim
