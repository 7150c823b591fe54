// docs/trees.md's four edits as short missions: each edited tree (XML only,
// trees/edits/) changes what the robot does, against the shipped tree on
// the same world.

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <regex>

#include "nodes/mission_nodes.h"
#include "tests/support/mission_fixture.h"

namespace trolleybot::nodes {
namespace {

using testsupport::MissionFixture;
using testsupport::oneRoom;

const std::string kTrees = std::string(TROLLEYBOT_SOURCE_DIR) + "/trees";

int countEvents(const MissionFixture& f, const std::string& what) {
  int n = 0;
  for (const MissionEvent& e : f.ctx.events) n += e.what.find(what) != std::string::npos;
  return n;
}

int started(const MissionResult& r, const std::string& id) {
  const auto it = r.node_counts.find(id);
  return it == r.node_counts.end() ? 0 : it->second.started;
}

/// The robot at the grasp pose of a trolley; the dock walled in, so that
/// every return fails.
hw::sim::World walledInDock() {
  const RobotModel model;
  const double back = model.gripper.offset + model.gripper.handle_to_centre;
  hw::sim::World w = oneRoom({{8.0, 3.0, 0.0}}, 12.0, 6.0, Pose2{8.0 - back, 3.0, 0.0});
  w.solids.push_back(hw::sim::Prism::wall({0.0, 3.6}, {3.0, 3.6}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({3.0, 3.6}, {3.0, 6.0}, 0.2));
  return w;
}

// Edit 1: a more patient return — nine tries (eight retries, each after a
// back-up and an 8 s wait) instead of the shipped six tries with 4 s waits.
// (No deferrals here: the trolley is given up after its first round of
// tries; the test below has the rounds.)
TEST(TreeEdits, APatientReturnTriesNineTimesAndWaitsLonger) {
  skills::SkillsOptions once;
  once.selection.max_deferrals = 0;
  MissionFixture shipped(walledInDock(), once), patient(walledInDock(), once);
  const MissionResult a = shipped.runFile(kTrees + "/find_and_fetch.xml", 400.0);
  const MissionResult b = patient.runFile(kTrees + "/edits/patient_return.xml", 400.0);
  EXPECT_EQ(countEvents(shipped, "return to the dock failed"), 6) << shipped.eventsText();
  EXPECT_EQ(countEvents(patient, "return to the dock failed"), 9) << patient.eventsText();
  EXPECT_EQ(started(a, "Sleep"), 5);
  EXPECT_EQ(started(b, "Sleep"), 8);
  // Given up in the end either way, after a longer wait.
  EXPECT_EQ(countEvents(shipped, "gave up on trolley 0"), 1) << shipped.eventsText();
  EXPECT_EQ(countEvents(patient, "gave up on trolley 0"), 1) << patient.eventsText();
  auto givenUpAt = [](const MissionFixture& f) {
    for (const MissionEvent& e : f.ctx.events)
      if (e.what.find("gave up on trolley 0") != std::string::npos) return e.t;
    return -1.0;
  };
  EXPECT_GT(givenUpAt(patient), givenUpAt(shipped) + 40.0);  // 8 x 8 s of waits against 5 x 4 s
}

// The shipped tree puts a trolley whose return failed down and off
// (MarkTrolleyFailed's put_off_failed_return: the load hides the floor
// ahead, and the map may hold someone who stood there), goes back for it,
// and gives it up once its deferrals are spent (one here).
TEST(TreeEdits, AFailedReturnPutsTheTrolleyDownAndGoesBackForIt) {
  skills::SkillsOptions twice;
  twice.selection.max_deferrals = 1;
  MissionFixture f(walledInDock(), twice);
  const MissionResult r = f.runFile(kTrees + "/find_and_fetch.xml", 600.0);
  EXPECT_EQ(countEvents(f, "return to the dock failed"), 2 * 6) << f.eventsText();
  EXPECT_EQ(countEvents(f, "trolley 0 put off for 60 s: return failed: "), 1) << f.eventsText();
  EXPECT_EQ(countEvents(f, "grasped trolley 0"), 2) << f.eventsText();
  EXPECT_EQ(countEvents(f, "gave up on trolley 0"), 1) << f.eventsText();
  EXPECT_EQ(f.ctx.trolleys.find(0)->state, skills::KnownTrolley::State::kFailed);
  EXPECT_FALSE(f.sim.holdingTrolley());
  EXPECT_TRUE(f.sim.collisions().empty());
  EXPECT_NE(r.outcome, "error") << r.reason;
}

// Edit 2: re-plan every 2 s while exploring (RateController around
// ComputePathToPose beside FollowPath in a PipelineSequence).
TEST(TreeEdits, ReplanningEveryTwoSecondsReplansWhileFollowing) {
  // Two long rooms: the drive to the door takes seconds (its frontier stays
  // open until the robot sees through the door).
  MissionFixture shipped(testsupport::twoRooms(24.0, 6.0, 1.2)), edited(testsupport::twoRooms(24.0, 6.0, 1.2));
  const MissionResult a = shipped.runFile(kTrees + "/find_and_fetch.xml", 300.0);
  const MissionResult b = edited.runFile(kTrees + "/edits/replan_every_2s.xml", 300.0);
  EXPECT_EQ(a.outcome, "complete") << shipped.eventsText();
  EXPECT_EQ(b.outcome, "complete") << edited.eventsText();
  EXPECT_GT(started(b, "ComputePathToPose"), 0);
  EXPECT_EQ(started(a, "ComputePathToPose"), 0);
  EXPECT_GE(edited.ctx.navigator.totalReplans(), shipped.ctx.navigator.totalReplans() + 3)
      << "shipped " << shipped.ctx.navigator.totalReplans() << ", edited " << edited.ctx.navigator.totalReplans()
      << "; ComputePathToPose " << started(b, "ComputePathToPose") << ", FollowPath " << started(b, "FollowPath")
      << ", in " << b.sim_time << " s\n"
      << edited.eventsText();
  EXPECT_TRUE(edited.sim.collisions().empty());
}

// Edit 3: a mission-time budget — here 15 s instead of the file's 300 s:
// exploring stops, the robot drives back to the dock and the mission ends
// there, incomplete, with the event saying why.
TEST(TreeEdits, ATimeBudgetStopsExploringAndEndsAtTheDock) {
  std::ifstream in(kTrees + "/edits/time_budget.xml");
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(xml.find("seconds=\"300\""), std::string::npos);
  xml = std::regex_replace(xml, std::regex("seconds=\"300\""), "seconds=\"15\"");
  xml = std::regex_replace(xml, std::regex("budget of 300 s"), "budget of 15 s");
  // A hall longer than the LiDAR sees from anywhere it gets to in 15 s.
  MissionFixture f(oneRoom({}, 40.0, 6.0, Pose2{2.0, 2.0, 0.0}));
  const MissionResult r =
      f.execute(std::make_unique<bt::Tree>(f.factory.createTreeFromText(
                    xml, "", missionBlackboard(f.ctx.inputs), &f.sim.clock(), "time_budget.xml", kTrees + "/edits")),
                300.0);
  EXPECT_EQ(r.outcome, "incomplete") << f.eventsText();
  EXPECT_EQ(countEvents(f, "budget of 15 s used up"), 1) << f.eventsText();
  EXPECT_EQ(countEvents(f, "at the dock: the mission ends"), 1) << f.eventsText();
  EXPECT_LT((f.sim.pose().position() - f.ctx.inputs.dock.position()).norm(), 2.5) << f.eventsText();
  EXPECT_LT(r.sim_time, 120.0);
  EXPECT_GT(f.ctx.openFrontiers(), 0) << "it stopped before the room was explored";
}

// Edit 4: a tree that never inspects proposals misses the trolley of the
// paper's Fig. 9 (behind the robot, out of the camera's view) that the
// shipped tree collects (Mission.TrolleyOutOfTheCamerasViewIsFoundThroughItsProposal).
TEST(TreeEdits, WithoutInspectionTheTrolleyBehindTheRobotIsMissed) {
  const hw::sim::World fig9 = oneRoom({{2.8, 3.0, M_PI}}, 10.0, 6.0, Pose2{5.0, 3.0, 0.0});
  MissionFixture shipped(fig9), edited(fig9);
  const MissionResult a = shipped.runFile(kTrees + "/find_and_fetch.xml", 400.0);
  const MissionResult b = edited.runFile(kTrees + "/edits/no_inspection.xml", 400.0);
  EXPECT_EQ(shipped.sim.collectedCount(), 1) << shipped.eventsText();
  EXPECT_EQ(edited.sim.collectedCount(), 0) << edited.eventsText();
  EXPECT_EQ(a.outcome, "complete");
  EXPECT_EQ(b.outcome, "gave_up") << "its proposal is left pending: " << edited.eventsText();
  EXPECT_EQ(started(b, "InspectProposal"), 0);
  EXPECT_GT(started(a, "InspectProposal"), 0);
}

// The shipped edits all load against the palette.
TEST(TreeEdits, TheEditedTreesLoad) {
  bt::BehaviorTreeFactory f;
  registerMissionNodes(f, nullptr);
  for (const char* name : {"patient_return.xml", "replan_every_2s.xml", "time_budget.xml", "no_inspection.xml"}) {
    SCOPED_TRACE(name);
    EXPECT_NO_THROW(f.createTreeFromFile(kTrees + "/edits/" + name, "", missionBlackboard(MissionInputs{})));
  }
}

}  // namespace
}  // namespace trolleybot::nodes
