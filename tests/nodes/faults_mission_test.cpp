// Whole missions under the simulator's injected faults (sim.faults): what the
// mission and its trees do when a grasp fails, a trolley slips out, the
// LiDAR goes silent or repeats itself, or the camera sees things.

#include <gtest/gtest.h>

#include "nodes/mission_nodes.h"
#include "tests/support/mission_fixture.h"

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
  const int frozen = f->sim.faultCounts().frames_frozen;
  EXPECT_LE(r.frames_repeated, frozen);
  EXPECT_GE(r.frames_repeated, frozen * 3 / 4);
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

}  // namespace
}  // namespace trolleybot::nodes
