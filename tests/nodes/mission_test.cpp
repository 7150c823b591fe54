// The mission's trees and nodes: the shipped trees load against the
// palette, broken trees are rejected with their line, halting a driving
// node stops the robot, and two short whole missions in the simulator.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "bt/factory.h"
#include "nodes/mission_nodes.h"
#include "tests/support/mission_fixture.h"
#include "tests/support/temp_dir.h"

namespace trolleybot::nodes {
namespace {

using testsupport::MissionFixture;
using testsupport::oneRoom;
using testsupport::twoRooms;

const std::string kTrees = std::string(TROLLEYBOT_SOURCE_DIR) + "/trees";

TEST(MissionTrees, ShippedTreesLoadAgainstThePalette) {
  bt::BehaviorTreeFactory f;
  registerMissionNodes(f, nullptr);
  for (const char* name : {"find_and_fetch.xml", "explore_only.xml", "explore_then_collect.xml", "explore_lite.xml"}) {
    SCOPED_TRACE(name);
    const bt::Tree t = f.createTreeFromFile(kTrees + "/" + name);
    EXPECT_GT(t.nodes().size(), 4u);
  }
}

TEST(MissionTrees, PaletteFileIsTheRegisteredNodes) {
  bt::BehaviorTreeFactory f;
  registerMissionNodes(f, nullptr);
  std::ifstream in(kTrees + "/trolleybot_nodes.xml");
  ASSERT_TRUE(in)
      << "trees/trolleybot_nodes.xml is missing (trolleybot bt models --mission > trees/trolleybot_nodes.xml)";
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(file, f.treeNodesModelXml(false))
      << "regenerate with: trolleybot bt models --mission > trees/trolleybot_nodes.xml";
}

TEST(MissionTrees, BrokenTreesAreRejectedWithTheirLine) {
  bt::BehaviorTreeFactory f;
  registerMissionNodes(f, nullptr);
  struct Case {
    const char* body;
    const char* expect;
  };
  const Case cases[] = {
      {"<NavigateToo target=\"{target}\"/>", "unknown node type 'NavigateToo'"},
      {"<IsTargetKind target_kind=\"{k}\" knd=\"frontier\"/>", "no port 'knd'"},
      {"<IsTargetKind target_kind=\"{k}\"/>", "missing required port 'kind'"},
      {"<SubTree ID=\"NoSuchTree\"/>", "NoSuchTree"},
      // What the issue's user tried: each fails at load now, not when ticked.
      {"<IsTargetKind target_kind=\"{k}\" kind=\"fronteir\"/>",
       "'fronteir' is not one of frontier | proposal | trolley"},
      {"<SelectNextTarget kinds=\"frontier,trolly\" target=\"{t}\" target_kind=\"{k}\"/>", "'trolly'"},
      {"<NavigateTo target=\"{goal}\"/>", "'goal', which nothing writes before it"},
      {"<BackUp distance=\"-1\"/>", "distance must be in [0, 10] m"},
      {"<IsStuck radius=\"0\"/>", "radius must be positive"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body);
    const std::string xml = std::string(
                                "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"T\">\n<Sequence>\n"
                                "<SelectNextTarget target=\"{t}\" target_kind=\"{k}\"/>") +
                            c.body + "\n</Sequence>\n</BehaviorTree>\n</root>\n";
    try {
      f.createTreeFromText(xml, "", nullptr, nullptr, "broken.xml");
      ADD_FAILURE() << "loaded";
    } catch (const bt::TreeLoadError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_EQ(e.line, 4) << e.what();
      EXPECT_EQ(e.file, "broken.xml");
    }
  }
}

TEST(MissionNodes, HaltingNavigationStopsTheRobot) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.5);
  // Explore for 1.5 s, then the Timeout halts NavigateTo.
  const MissionResult r = f.run(R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
      <SelectNextTarget target="{target}" target_kind="{kind}"/>
      <Timeout msec="1500"><NavigateTo target="{target}"/></Timeout>
    </Sequence></BehaviorTree></root>)",
                                60.0);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_GT(r.distance, 0.2) << "it drove before the halt";
  EXPECT_EQ(f.ctx.navigator.status(), skills::Navigator::Status::kIdle);
  // The executive's last command was a stop; the base brakes to rest.
  for (int i = 0; i < 40; ++i) f.sim.step();
  EXPECT_NEAR(f.sim.speed(), 0.0, 1e-9);
}

TEST(Mission, ShortMissionCollectsItsTrolley) {
  MissionFixture f(oneRoom({{6.5, 2.0, 0.0}}));
  const MissionResult r = f.runFile(kTrees + "/find_and_fetch.xml", 400.0);
  EXPECT_EQ(r.outcome, "complete") << f.eventsText();
  EXPECT_EQ(f.sim.collectedCount(), 1);
  EXPECT_TRUE(f.sim.collisions().empty());
  // The grasp changes the safety check's mask at once: the trolley's own
  // returns in the scan before the grasp are no obstacle to the footprint
  // with the load (they stopped the robot for a period after every grasp).
  EXPECT_EQ(r.safety_stops, 0) << f.eventsText();
  EXPECT_GT(f.sim.coverage().fraction(), 0.9);
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
  const skills::KnownTrolley& k = f.ctx.trolleys.trolleys()[0];
  EXPECT_EQ(k.state, skills::KnownTrolley::State::kCollected);
  // Known where it was found (the report matches the world's trolleys by
  // it), not only at the dock where it was put down.
  ASSERT_TRUE(k.found_at.has_value());
  EXPECT_NEAR(k.found_at->x, 6.5, 0.2);
  EXPECT_NEAR(k.found_at->y, 2.0, 0.2);
  EXPECT_GT((k.pose.position() - k.found_at->position()).norm(), 2.0);
  EXPECT_GT(k.collected_at, 0.0);
}

/// A 12 m x 6 m room with one trolley at `trolley` (heading 0) and the
/// robot standing at its grasp pose, the gripper on the handle.
hw::sim::World roomWithTheRobotAtTheGraspPose(const Pose2& trolley) {
  const RobotModel model;
  const double back = model.gripper.offset + model.gripper.handle_to_centre;
  return oneRoom({trolley}, 12.0, 6.0, Pose2{trolley.x - back, trolley.y, 0.0});
}

/// The nearest trolley taken to the dock, and nothing else.
const char* const kGraspAndReturn = R"(
    <root BTCPP_format="4"><BehaviorTree ID="GraspAndReturn"><Sequence>
      <SelectNextTarget kinds="trolley" target="{target}" target_kind="{target_kind}"/>
      <ApproachTrolley target="{target}"/>
      <Grasp target="{target}"/>
      <ReturnToDock/>
      <Release/>
    </Sequence></BehaviorTree></root>)";

// Right after a grasp the scan before it still holds the trolley's own
// returns, now inside the footprint with the load: the safety check must
// take the load's mask at once (it stopped the robot on the first reverse
// move after every grasp it started with the wheel already straight).
TEST(Mission, AGraspDoesNotStopTheRobotOnItsOwnTrolley) {
  // The robot at the grasp pose of a trolley ahead, the dock straight behind.
  const Pose2 trolley{8.0, 3.0, 0.0};
  hw::sim::World w = roomWithTheRobotAtTheGraspPose(trolley);
  w.dock = {{3.5, 3.0, 0.0}, 0.8};
  MissionFixture f(w);
  const MissionResult r = f.run(kGraspAndReturn, 60.0);
  // The tree succeeded before the room was all explored.
  EXPECT_EQ(r.outcome, "incomplete") << f.eventsText();
  EXPECT_EQ(f.sim.collectedCount(), 1);
  EXPECT_EQ(r.safety_stops, 0) << f.eventsText();
  EXPECT_TRUE(f.sim.collisions().empty());
}

// The final approach drives straight to the grasp pose of the trolley's
// estimate, its returns ignored, and the bumper stands 5 cm from the frame
// there. An estimate 8 cm too deep drives the base into the frame (terminal
// seed 1 with every fault, stop 52: a moved trolley); the guard now stops
// the approach 2 cm before the frame, arrived, and the grasp takes the
// handle from there. With manipulation.approach_contact 0, the contact.
TEST(Mission, AFinalApproachToAnEstimateTooDeepStopsAtTheFrame) {
  const Pose2 trolley{8.0, 3.0, 0.0};
  const RobotModel model;
  const double back = model.gripper.offset + model.gripper.handle_to_centre;
  for (const double contact : {0.02, 0.0}) {
    SCOPED_TRACE(contact);
    // Lined up 0.6 m behind the grasp pose.
    skills::SkillsOptions o;
    o.manipulation.approach_contact = contact;
    // The plain mean of the sightings: the 1000 below keep the estimate
    // where it is (as a camera whose estimate is biased would).
    o.manipulation.sighting_memory = 0;
    hw::sim::World w = oneRoom({trolley}, 12.0, 6.0, Pose2{trolley.x - back - 0.6, trolley.y, 0.0});
    w.dock = {{3.0, 3.0, 0.0}, 0.8};
    MissionFixture f(w, o);
    f.look(0.3);
    const std::vector<int> seen = f.see({{trolley.x + 0.08, trolley.y, 0.0}});
    ASSERT_EQ(seen.size(), 1u);
    f.ctx.trolleys.find(seen[0])->sightings = 1000;  // a mean of many: the camera's next frames hardly move it
    const MissionResult r = f.run(kGraspAndReturn, 60.0);
    if (contact > 0.0) {
      EXPECT_TRUE(f.sim.collisions().empty()) << f.eventsText();
      EXPECT_NE(f.eventsText().find("stopped with the trolley's frame 2 cm ahead"), std::string::npos)
          << f.eventsText();
      // Held nearer than the estimate put it: the load's outline still covers its returns.
      EXPECT_EQ(f.sim.collectedCount(), 1) << f.eventsText();
      EXPECT_EQ(r.safety_stops, 0) << f.eventsText();
    } else {
      EXPECT_FALSE(f.sim.collisions().empty())
          << "the estimate is not deep enough to show anything: " << f.eventsText();
    }
  }
}

// A building with an open outside door: the exploration area (the world's
// bounds, as `trolleybot run` passes them) keeps the robot from exploring
// the street; without it the frontiers outside never run out.
TEST(Mission, AnOpenOutsideDoorDoesNotSendTheRobotIntoTheStreet) {
  hw::sim::World w = oneRoom({}, 9.0, 6.0);
  // A 1.6 m doorway in the right-hand wall, the outside beyond it open.
  w.solids.erase(w.solids.begin() + 1);
  w.solids.push_back(hw::sim::Prism::wall({9.0, 0.0}, {9.0, 2.1}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({9.0, 3.9}, {9.0, 6.0}, 0.2));
  w.fitBounds(0.5);
  const double farthest_allowed = w.bounds_max.x() + 1.5;
  auto farthest = [](const std::vector<Pose2>& trajectory) {
    double x = -1e9;
    for (const Pose2& p : trajectory) x = std::max(x, p.x);
    return x;
  };
  {
    MissionFixture f(w);
    const MissionResult r = f.runFile(kTrees + "/explore_only.xml", 400.0);
    EXPECT_EQ(r.outcome, "complete") << f.eventsText();
    EXPECT_LT(farthest(f.sim.trajectory()), farthest_allowed);
    EXPECT_TRUE(f.sim.collisions().empty());
  }
  {
    MissionFixture f(w, skills::SkillsOptions{}, 1, /*bounded=*/false);
    const MissionResult r = f.runFile(kTrees + "/explore_only.xml", 120.0);
    // The frontiers outside never run out, and the robot went out through
    // the door (a metre past the wall's outer face).
    EXPECT_NE(r.outcome, "complete");
    EXPECT_GT(farthest(f.sim.trajectory()), 9.1 + 1.0) << "without an area it explores outside\n" << f.eventsText();
  }
}

// Every strategy of the exploration benchmark explores the two rooms to the
// end with its tree (explore_lite with trees/explore_lite.xml: re-selecting
// at 0.33 Hz while it drives), without a collision.
TEST(Mission, EveryExplorationStrategyExploresTwoRooms) {
  double tsppc_coverage = 0.0;  // the first strategy's (the paper's): what the others must see too
  for (const std::string& strategy : skills::selectionStrategies()) {
    SCOPED_TRACE(strategy);
    skills::SkillsOptions o;
    o.targets.strategy = strategy;
    MissionFixture f(twoRooms(), o);
    const std::string tree = strategy == "explore_lite" ? "/explore_lite.xml" : "/explore_only.xml";
    const MissionResult r = f.runFile(kTrees + tree, 400.0);
    const double coverage = f.sim.coverage().fraction();
    if (strategy == "tsppc") tsppc_coverage = coverage;
    // explore_lite ignores frontiers under 0.75 m and may end with some open, having seen less.
    if (strategy != "explore_lite") {
      EXPECT_EQ(r.outcome, "complete") << f.eventsText();
      EXPECT_GE(coverage, 0.97 * tsppc_coverage) << f.eventsText();
    }
    EXPECT_GT(coverage, 0.5) << f.eventsText();
    EXPECT_TRUE(f.sim.collisions().empty());
  }
}

// The stuck guard's anchor follows the robot every control period, not only
// when SelectNextTarget runs: a robot that drove off (to collect a trolley,
// here to a frontier) and came back to where the selection last ran has
// moved. With the anchor kept by the selection, terminal seed 2 returned to
// the dock after 232 s of collecting and was taken for stuck (4/8).
TEST(Mission, TheStuckGuardFollowsTheRobotBetweenSelections) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence>
      <SelectNextTarget target="{target}" target_kind="{target_kind}" kinds="frontier"/>
      <NavigateTo target="{target}"/>
    </Sequence></BehaviorTree></root>)";
  const Pose2 start = f.sim.pose();
  const MissionResult r = f.run(xml, 120.0);
  // The tree succeeded before the room was all explored.
  EXPECT_EQ(r.outcome, "incomplete") << f.eventsText();
  ASSERT_GT((f.sim.pose().position() - start.position()).norm(), 1.0) << "the robot drove somewhere";
  // Still since it arrived, not since the start: the history follows the robot.
  EXPECT_GT(f.ctx.motion.stillSince(0.3), 0.5);
  EXPECT_LE(f.ctx.motion.stillSince(0.3), f.ctx.now);
}

// A mission is a function of (world, seed, tree, params): the same mission
// twice — here with a sensor seed of its own, so that the noise matters —
// decides the same at every step: the same events at the same simulated
// times, the same distance and end pose, to the last bit.
TEST(Mission, TheSameMissionTwiceIsTheSameMission) {
  auto once = [](std::string* events, Pose2* end) {
    MissionFixture f(oneRoom({{6.5, 4.0, 0.3}}), 7);
    const MissionResult r = f.runFile(kTrees + "/find_and_fetch.xml", 400.0);
    *events = f.eventsText();
    *end = f.sim.pose();
    return r;
  };
  std::string ea, eb;
  Pose2 pa, pb;
  const MissionResult a = once(&ea, &pa), b = once(&eb, &pb);
  EXPECT_EQ(a.outcome, "complete") << ea;
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.sim_time, b.sim_time);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.scans, b.scans);
  EXPECT_EQ(a.ticks, b.ticks);
  EXPECT_EQ(a.safety_stops, b.safety_stops);
  EXPECT_EQ(ea, eb);
  EXPECT_EQ(pa.x, pb.x);
  EXPECT_EQ(pa.y, pb.y);
  EXPECT_EQ(pa.yaw, pb.yaw);
}

// The fast profile's pipelined mapping: a scan is mapped one control period
// after it arrives, its segmentation done meanwhile — on the executive's
// thread or on a second core. The mission is the same either way, to the
// last bit (the map lags by whole periods, never by how long a thread took),
// and it still collects its trolley.
TEST(Mission, ThePipelinedMapperMapsTheSameOnASecondCore) {
  auto once = [](bool threaded, std::string* events, Pose2* end) {
    world_model::WorldModelOptions wm;
    wm.mapper.latency_periods = 1;
    wm.mapper.prepare_thread = threaded;
    MissionFixture f(oneRoom({{6.5, 4.0, 0.3}}), skills::SkillsOptions{}, 7, true, wm);
    const MissionResult r = f.runFile(kTrees + "/find_and_fetch.xml", 400.0);
    *events = f.eventsText();
    *end = f.sim.pose();
    EXPECT_EQ(f.sim.collectedCount(), 1) << *events;
    return r;
  };
  std::string ea, eb;
  Pose2 pa, pb;
  const MissionResult a = once(false, &ea, &pa), b = once(true, &eb, &pb);
  EXPECT_EQ(a.outcome, "complete") << ea;
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_EQ(a.sim_time, b.sim_time);
  EXPECT_EQ(a.distance, b.distance);
  EXPECT_EQ(a.scans, b.scans);
  EXPECT_GT(a.scans, 0);
  EXPECT_EQ(a.safety_stops, b.safety_stops);
  EXPECT_EQ(ea, eb);
  EXPECT_EQ(pa.x, pb.x);
  EXPECT_EQ(pa.y, pb.y);
  EXPECT_EQ(pa.yaw, pb.yaw);
}

// A robot that never gets anywhere (here: a tree that selects targets and
// never drives to them) ends the mission as given up once it has not moved
// for IsStuck's duration, with the reason, instead of retrying until
// the time runs out.
TEST(Mission, AStuckRobotGivesUpWithItsReasonBeforeTheTimeout) {
  MissionFixture f(oneRoom({{6.5, 2.0, 0.0}}));
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence>
      <ReactiveSequence>
        <Inverter><IsStuck radius="0.3" duration="5"/></Inverter>
        <ForceSuccess><KeepRunningUntilFailure><Sequence>
          <SelectNextTarget target="{target}" target_kind="{target_kind}"/>
          <AlwaysSuccess/>
        </Sequence></KeepRunningUntilFailure></ForceSuccess>
      </ReactiveSequence>
      <ExplorationComplete/>
    </Sequence></BehaviorTree></root>)";
  const MissionResult r = f.run(xml, 60.0);
  EXPECT_EQ(r.outcome, "gave_up") << f.eventsText();
  EXPECT_LT(r.sim_time, 10.0);
  EXPECT_NE(f.eventsText().find("stuck: not moved 0.3 m"), std::string::npos) << f.eventsText();
}

// A trolley given up while held is put down where the robot stands, and is
// known there: the camera's next look at it finds the same trolley, given
// up, not a new one to approach.
TEST(MissionNodes, ATrolleyGivenUpWhileHeldIsKnownWhereItWasPutDown) {
  const Pose2 trolley{8.0, 3.0, 0.0};
  MissionFixture f(roomWithTheRobotAtTheGraspPose(trolley));
  const MissionResult r = f.run(R"(
    <root BTCPP_format="4"><BehaviorTree ID="GraspAndGiveUp"><Sequence>
      <SelectNextTarget kinds="trolley" target="{target}" target_kind="{target_kind}"/>
      <ApproachTrolley target="{target}"/>
      <Grasp target="{target}"/>
      <BackUp distance="1.5"/>
      <MarkTrolleyFailed target="{target}"/>
      <Sleep msec="3000"/>
    </Sequence></BehaviorTree></root>)",
                                60.0);
  // The tree succeeded before the room was all explored.
  EXPECT_EQ(r.outcome, "incomplete") << f.eventsText();
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u) << "seen again as a new trolley: " << f.eventsText();
  const skills::KnownTrolley& k = f.ctx.trolleys.trolleys()[0];
  EXPECT_EQ(k.state, skills::KnownTrolley::State::kFailed);
  EXPECT_NEAR(k.pose.x, trolley.x - 1.5, 0.2) << "known where it was put down";
  EXPECT_NEAR(k.pose.y, trolley.y, 0.2);
  ASSERT_TRUE(k.found_at.has_value());
  EXPECT_NEAR(k.found_at->x, trolley.x, 0.2) << "and where it was found";
}

// A safety check stricter than the planner (a 0.6 m margin against the
// planner's 0.1 m: every path past the pillar trips it, as a return the map
// does not hold would) stops the robot; after
// skills.safety.stop_patience of stops (within twice that span) the
// navigation fails with that reason and the tree recovers (backs up, tries
// again, gives the target up) instead of standing there until the stall
// timer re-plans into the same spot. No collision.
TEST(Mission, StoppedByTheSafetyCheckTheNavigationFailsAfterItsPatience) {
  hw::sim::World w = oneRoom({}, 12.0, 6.0);
  // A pillar on the way: every path passes it nearer than 0.6 m.
  w.solids.push_back(hw::sim::Prism::cylinder({4.5, 3.0}, 0.3, 0.0, 3.0, hw::sim::PointClass::kPillar));
  skills::SkillsOptions options;
  options.safety.margin = 0.6;
  MissionFixture f(std::move(w), options);
  const MissionResult r = f.runFile(kTrees + "/explore_only.xml", 150.0);
  EXPECT_TRUE(f.sim.collisions().empty()) << f.eventsText();
  ASSERT_GE(r.safety_stop_episodes, 1) << "the check never stopped the robot: " << f.eventsText();
  EXPECT_NE(f.eventsText().find("stopped by the safety check for 1.0 s"), std::string::npos) << f.eventsText();
  // Here every run of stops is a stand-still before the pillar's return:
  // each ends with the patience (20 periods at 20 Hz), none outlasts it by
  // more than a period.
  const std::string events = f.eventsText();
  int aborts = 0;
  for (size_t at = events.find("stopped by the safety check for"); at != std::string::npos;
       at = events.find("stopped by the safety check for", at + 1))
    ++aborts;
  EXPECT_LE(r.safety_stops, 21 * (aborts + 1)) << events;
}

// A failed approach (no path to the pre-grasp pose yet, the path blocked on
// the way) puts the trolley off: the map grows, a way may show. After
// max_deferrals it is given up, and a failed grasp is given up at once.
// A trolley the selection cannot reach (its pre-grasp pose outside the
// room) is put off after three drops, like a failed approach, and given up
// only when its deferrals are used up.
TEST(MissionNodes, ATrolleyTheSelectionCannotReachIsPutOffBeforeItIsGivenUp) {
  MissionFixture f(oneRoom({}, 9.0, 6.0));
  f.look(0.5);
  // Its handle faces the left wall: the pre-grasp pose lies beyond it.
  f.see({{1.0, 3.0, 0.0}});
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
  const int id = f.ctx.trolleys.trolleys()[0].id;
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main">
      <SelectNextTarget kinds="trolley" recheck_wait="0" target="{target}" target_kind="{target_kind}"/></BehaviorTree></root>)";
  auto selectOnce = [&] {
    f.execute(std::make_unique<bt::Tree>(f.factory.createTreeFromText(xml, "", nullptr, &f.sim.clock())), 1.0);
    return f.ctx.trolleys.find(id)->state;
  };
  const int deferrals = f.skills.selection.max_deferrals;
  ASSERT_GE(deferrals, 1);
  int selections = 0;
  while (selectOnce() == skills::KnownTrolley::State::kSeen && selections < 50) ++selections;
  EXPECT_EQ(f.ctx.trolleys.find(id)->state, skills::KnownTrolley::State::kFailed) << f.eventsText();
  EXPECT_EQ(f.ctx.memory.trolleyDeferrals(id), deferrals) << f.eventsText();
  EXPECT_EQ(f.ctx.trolleys.find(id)->reason, "no path to its pre-grasp pose");
  // Three drops per deferral and three more before it is given up.
  EXPECT_EQ(selections + 1, 3 * (deferrals + 1)) << f.eventsText();
}

// A proposal no viewpoint of which the robot can reach (here a trolley
// behind a knee-high wall across the room: the LiDAR sees it over the wall,
// the robot cannot drive round) is put off after three selections, skipped
// while it is put off, and rejected only when its deferrals are used up
// (a proposal's side of the room may simply not be mapped yet).
TEST(MissionNodes, AProposalWithoutAReachableViewpointIsPutOffBeforeItIsRejected) {
  hw::sim::World w = oneRoom({{9.2, 3.0, 0.0}}, 12.0, 6.0, Pose2{5.5, 3.0, M_PI});
  w.solids.push_back(hw::sim::Prism::box({7.5, 3.0}, {0.3, 6.0}, 0.0, 0.0, 0.4, hw::sim::PointClass::kObstacle));
  skills::SkillsOptions options;
  options.selection.defer_time = 5.0;
  MissionFixture f(std::move(w), options);
  f.look(0.5);
  int id = -1;
  for (const auto& p : f.ctx.mapper.map().proposals)
    if (p.state == world_model::ProposalState::kNew && (p.centroid - Vec2(9.2, 3.0)).norm() < 0.8) id = p.id;
  ASSERT_GE(id, 0) << "the LiDAR proposes the trolley behind the wall (" << f.ctx.mapper.map().proposals.size()
                   << " proposals)";
  auto state = [&] {
    for (const auto& p : f.ctx.mapper.map().proposals)
      if (p.id == id) return p.state;
    return world_model::ProposalState::kRejected;
  };
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main">
      <SelectNextTarget kinds="frontier,proposal" target="{target}" target_kind="{target_kind}"/></BehaviorTree></root>)";
  auto selectOnce = [&] {
    f.execute(std::make_unique<bt::Tree>(f.factory.createTreeFromText(xml, "", nullptr, &f.sim.clock())), 1.0);
    const skills::SelectionStats& st = f.ctx.selector.lastStats();
    return std::count(st.dropped_proposals.begin(), st.dropped_proposals.end(), id) > 0;
  };
  const int deferrals = f.skills.selection.max_deferrals;
  ASSERT_GE(deferrals, 1);
  for (int k = 0; k < deferrals; ++k) {
    for (int drop = 0; drop < 3; ++drop) {
      ASSERT_TRUE(selectOnce()) << "selection " << drop << " of deferral " << k << "\n" << f.eventsText();
      ASSERT_NE(f.ctx.selector.lastStats().targets, 0) << "a frontier keeps the selection going";
    }
    EXPECT_EQ(state(), world_model::ProposalState::kNew) << f.eventsText();
    EXPECT_EQ(f.ctx.memory.proposalDeferrals(id), k + 1);
    EXPECT_TRUE(f.ctx.memory.proposalPutOff(id, f.ctx.now));
    // Put off: not a candidate until its time.
    EXPECT_FALSE(selectOnce()) << f.eventsText();
    f.look(f.skills.selection.defer_time);
  }
  for (int drop = 0; drop < 3; ++drop) ASSERT_TRUE(selectOnce()) << f.eventsText();
  EXPECT_EQ(state(), world_model::ProposalState::kRejected) << f.eventsText();
  EXPECT_NE(f.eventsText().find("no viewpoint the robot can reach, rejected"), std::string::npos) << f.eventsText();
}

// Frontiers given up after failed navigations come back once when nothing
// else is left (the robot stands elsewhere, the map has grown); those
// reached and still open do not, and a second give-up is final.
TEST(MissionNodes, AFrontierGivenUpAfterFailedNavigationsIsTriedAgainWhenNothingElseIsLeft) {
  MissionFixture f(twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
  f.look(0.3);
  const world_model::HybridMap& map = f.ctx.mapper.map();
  const world_model::Frontier* behind = testsupport::frontierBeyond(map, 6.6);
  ASSERT_NE(behind, nullptr) << map.frontiers.size() << " frontiers, none in the east room";
  const Vec2 failed = behind->target;
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main">
      <SelectNextTarget kinds="frontier" target="{target}" target_kind="{target_kind}"/></BehaviorTree></root>)";
  // The selection's target, if any.
  auto selectOnce = [&](MissionFixture& m) -> std::optional<skills::Target> {
    auto bb = bt::Blackboard::create();
    m.execute(std::make_unique<bt::Tree>(m.factory.createTreeFromText(xml, "", bb, &m.sim.clock())), 1.0);
    const std::optional<bt::Any> got = bb->get("target");
    if (!got) return std::nullopt;
    return std::any_cast<skills::Target>(got->raw());
  };
  // Every frontier given up as reached and still open: none comes back.
  for (const world_model::Frontier& fr : map.frontiers) f.ctx.memory.giveUpFrontier(fr.target, false);
  EXPECT_FALSE(selectOnce(f).has_value()) << f.eventsText();
  EXPECT_EQ(f.eventsText().find("tried again"), std::string::npos) << f.eventsText();
  // The east room's given up after failed navigations: it comes back once.
  f.ctx.memory.giveUpFrontier(failed, true);
  f.ctx.memory.recordFailure(failed);
  f.ctx.memory.recordFailure(failed);
  const std::optional<skills::Target> t = selectOnce(f);
  ASSERT_TRUE(t.has_value()) << f.eventsText();
  EXPECT_EQ(t->kind, skills::TargetKind::kFrontier);
  EXPECT_LT((t->point - failed).norm(), f.skills.selection.blacklist_radius);
  EXPECT_NE(f.eventsText().find("given up earlier: tried again"), std::string::npos) << f.eventsText();
  EXPECT_EQ(f.ctx.memory.recordFailure(failed), 1) << "its failures are counted afresh";
  // Given up a second time: final, the exploration ends.
  f.ctx.memory.giveUpFrontier(failed, true);
  EXPECT_FALSE(selectOnce(f).has_value()) << f.eventsText();
  // Off: no retry at all.
  skills::SkillsOptions off;
  off.selection.frontier_retries = 0;
  MissionFixture g(twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}), off);
  g.look(0.3);
  for (const world_model::Frontier& fr : g.ctx.mapper.map().frontiers) g.ctx.memory.giveUpFrontier(fr.target, true);
  EXPECT_FALSE(selectOnce(g).has_value()) << g.eventsText();
}

// A frontier target done again and again at one place (it comes back each
// time: the face of a counter seen, then lost) is not selected again after
// max_frontier_visits; targets at other places count apart.
TEST(MissionNodes, AFrontierDoneAgainAndAgainAtOnePlaceIsNotSelectedAgain) {
  auto visits = [](int most) {
    skills::SkillsOptions o;
    o.selection.max_frontier_visits = most;
    auto f = std::make_unique<MissionFixture>(oneRoom({}, 5.0, 4.0), o);
    f->look(0.5);
    EXPECT_TRUE(f->ctx.mapper.map().frontiers.empty()) << "a fully seen room: every frontier target is done at once";
    const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main">
        <NavigateTo target="{target}"/></BehaviorTree></root>)";
    auto navigate = [&](const Vec2& p) {
      auto bb = bt::Blackboard::create();
      skills::Target t;
      t.kind = skills::TargetKind::kFrontier;
      t.point = p;
      t.goal = {p.x() - 1.0, p.y(), 0.0};
      bb->set("target", bt::Any(t));
      f->execute(std::make_unique<bt::Tree>(f->factory.createTreeFromText(xml, "", bb, &f->sim.clock())), 1.0);
    };
    navigate({3.5, 2.0});
    navigate({3.8, 2.2});  // the same place
    navigate({1.0, 1.0});  // another
    return f;
  };
  const auto on = visits(2);
  ASSERT_EQ(on->ctx.memory.givenUpFrontiers().size(), 1u) << on->eventsText();
  EXPECT_LT((on->ctx.memory.givenUpFrontiers()[0] - Vec2(3.8, 2.2)).norm(), 1e-9);
  EXPECT_NE(on->eventsText().find("done 2 times and back again: not selected again"), std::string::npos)
      << on->eventsText();
  const auto off = visits(0);
  EXPECT_TRUE(off->ctx.memory.givenUpFrontiers().empty()) << off->eventsText();
}

TEST(MissionNodes, AFailedApproachPutsTheTrolleyOffThenGivesItUp) {
  MissionFixture f(oneRoom({{6.5, 2.0, 0.0}}));
  f.see({{6.5, 2.0, 0.0}, {4.0, 4.5, 0.0}});
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 2u);
  const int a = f.ctx.trolleys.trolleys()[0].id, b = f.ctx.trolleys.trolleys()[1].id;
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="Main">
      <MarkTrolleyFailed target="{target}"/></BehaviorTree></root>)";
  auto mark = [&](int id, const std::string& reason) {
    f.ctx.trolleys.find(id)->reason = reason;
    auto bb = bt::Blackboard::create();
    skills::Target t;
    t.kind = skills::TargetKind::kTrolley;
    t.id = id;
    bb->set("target", bt::Any(t));
    f.execute(std::make_unique<bt::Tree>(f.factory.createTreeFromText(xml, "", bb, &f.sim.clock())), 1.0);
    return f.ctx.trolleys.find(id)->state;
  };
  const int deferrals = f.skills.selection.max_deferrals;
  ASSERT_GE(deferrals, 1);
  for (int k = 0; k < deferrals; ++k) {
    EXPECT_EQ(mark(a, "approach failed: no path (no_path): every reachable state was explored"),
              skills::KnownTrolley::State::kSeen)
        << f.eventsText();
    EXPECT_TRUE(f.ctx.memory.trolleyPutOff(a, f.sim.clock().now()));
  }
  EXPECT_EQ(mark(a, "approach failed: the path became blocked"), skills::KnownTrolley::State::kFailed)
      << f.eventsText();
  // A failed grasp is put off like a failed approach (put_off_failed_grasp).
  EXPECT_EQ(mark(b, "grasp failed: the handle is not within reach"), skills::KnownTrolley::State::kSeen);
  EXPECT_TRUE(f.ctx.memory.trolleyPutOff(b, f.sim.clock().now()));
}

// The paper's Fig. 9: a trolley the camera cannot see (behind the robot,
// outside the frustum) is found through its LiDAR proposal, inspected,
// confirmed and collected.
TEST(Mission, TrolleyOutOfTheCamerasViewIsFoundThroughItsProposal) {
  MissionFixture f(oneRoom({{2.8, 3.0, M_PI}}, 10.0, 6.0, Pose2{5.0, 3.0, 0.0}));
  ASSERT_FALSE(world_model::inCameraView(f.robot, f.sim.pose(), {2.8, 3.0}));
  ASSERT_TRUE(f.sim.detections().empty());
  const MissionResult r = f.runFile(kTrees + "/find_and_fetch.xml", 400.0);
  EXPECT_EQ(f.sim.collectedCount(), 1) << r.outcome << "\n" << f.eventsText();
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
  EXPECT_GE(f.ctx.trolleys.trolleys()[0].proposal, 0) << "confirmed through a proposal";
  EXPECT_TRUE(f.sim.collisions().empty());
}

}  // namespace
}  // namespace trolleybot::nodes
