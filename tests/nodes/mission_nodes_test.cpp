// Every mission node alone (nodes/actions/, nodes/conditions/): its ports in
// and out, each failure reason in error_code, and that halting stops what
// it started — each on a tiny world through the fixture library.

#include <gtest/gtest.h>

#include <cmath>

#include "bt/factory.h"
#include "nodes/executive.h"
#include "nodes/mission_nodes.h"
#include "tests/support/mission_fixture.h"

namespace trolleybot::nodes {
namespace {

using testsupport::MissionFixture;
using testsupport::oneRoom;

/// A one-node tree (the body of <BehaviorTree>) run on `f` for at most
/// `seconds`, with the mission's inputs and `extra` entries on its
/// blackboard; returns the blackboard to read the outputs from.
bt::Blackboard::Ptr runTree(MissionFixture& f, const std::string& body, double seconds, MissionResult* result,
                            const std::function<void(bt::Blackboard&)>& extra = {}) {
  bt::Blackboard::Ptr bb = missionBlackboard(f.ctx.inputs);
  if (extra) extra(*bb);
  const std::string xml = "<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\">" + body + "</BehaviorTree></root>";
  *result = f.execute(std::make_unique<bt::Tree>(f.factory.createTreeFromText(xml, "", bb, &f.sim.clock())), seconds);
  return bb;
}

std::string stringEntry(const bt::Blackboard& bb, const std::string& key) {
  const std::optional<bt::Any> v = bb.get(key);
  return v ? std::any_cast<std::string>(v->raw()) : "<unset>";
}

skills::Target frontierTarget(const Vec2& point, const Pose2& goal) {
  skills::Target t;
  t.kind = skills::TargetKind::kFrontier;
  t.point = point;
  t.goal = goal;
  return t;
}

// ------------------------------------------------------------ SelectNextTarget

TEST(SelectNextTarget, WritesTheTargetAndItsKind) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  const auto bb = runTree(f, R"(<SelectNextTarget kinds="frontier" target="{t}" target_kind="{k}"/>)", 1.0, &r);
  EXPECT_EQ(r.outcome, "incomplete") << f.eventsText();
  EXPECT_EQ(stringEntry(*bb, "k"), "frontier");
  ASSERT_TRUE(bb->get("t").has_value());
  EXPECT_EQ(std::any_cast<skills::Target>(bb->get("t")->raw()).kind, skills::TargetKind::kFrontier);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "none");
}

TEST(SelectNextTarget, NothingLeftIsAFailureWithItsCode) {
  MissionFixture f(oneRoom({}, 5.0, 4.0));
  f.look(0.5);
  ASSERT_TRUE(f.ctx.mapper.map().frontiers.empty()) << "a small room is seen whole at once";
  MissionResult r;
  const auto bb = runTree(f, R"(<SelectNextTarget target="{t}" target_kind="{k}"/>)", 1.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_left");
  EXPECT_FALSE(bb->get("t").has_value());
}

TEST(SelectNextTarget, AKindsValueFromTheBlackboardIsCheckedWhenTicked) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  runTree(f, R"(<SelectNextTarget kinds="{kinds}" target="{t}" target_kind="{k}"/>)", 1.0, &r,
          [](bt::Blackboard& bb) { bb.set("kinds", bt::Any(std::string("frontier,trolly"))); });
  EXPECT_EQ(r.outcome, "error");
  EXPECT_NE(r.reason.find("'trolly' is not one of frontier | proposal | trolley"), std::string::npos) << r.reason;
  EXPECT_EQ(r.reason.find("T/SelectNextTarget: T/SelectNextTarget"), std::string::npos)
      << "the path once: " << r.reason;
}

// ------------------------------------------------------------ NavigateTo

TEST(NavigateTo, AGoalInsideAWallFailsWithItsCodeAndIsGivenUpAfterGiveUpAfter) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  // A frontier still open, its goal pose on the far wall: blocked.
  ASSERT_FALSE(f.ctx.mapper.map().frontiers.empty());
  const skills::Target t = frontierTarget(f.ctx.mapper.map().frontiers[0].target, {12.0, 3.0, 0.0});
  MissionResult r;
  auto bb = runTree(f, R"(<NavigateTo target="{target}" give_up_after="1" viewpoint="false"/>)", 5.0, &r,
                    [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
  EXPECT_EQ(r.outcome, "gave_up") << f.eventsText();
  const std::string code = stringEntry(*bb, "error_code");
  EXPECT_TRUE(code == "goal_blocked" || code == "no_path") << code;
  EXPECT_FALSE(stringEntry(*bb, "error_msg").empty());
  EXPECT_TRUE(f.ctx.memory.frontierGivenUp(t.point)) << "give_up_after=1: the first failure gives it up";
}

TEST(NavigateTo, AFrontierTargetIsDoneWhenItIsExplored) {
  MissionFixture f(oneRoom({}, 5.0, 4.0));
  f.look(0.5);
  // No frontier near the point: explored already.
  MissionResult r;
  auto bb = runTree(f, R"(<NavigateTo target="{target}"/>)", 1.0, &r, [](bt::Blackboard& b) {
    b.set("target", bt::Any(frontierTarget({3.0, 2.0}, {2.0, 2.0, 0.0})));
  });
  EXPECT_EQ(r.outcome, "complete") << f.eventsText();
  EXPECT_EQ(stringEntry(*bb, "error_code"), "none");
}

// ------------------------------------------------------------ NavigateToPose

TEST(NavigateToPose, DrivesToAPoseWrittenInTheTree) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  runTree(f, R"(<NavigateToPose goal="4.5;3.0;0.0"/>)", 60.0, &r);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  EXPECT_NE(r.outcome, "timeout") << f.eventsText();
  EXPECT_LT((f.sim.pose().position() - Vec2(4.5, 3.0)).norm(), 0.3) << f.eventsText();
}

TEST(NavigateToPose, DrivesToTheDockEmptyHanded) {
  MissionFixture f(oneRoom({}, 12.0, 6.0, Pose2{6.0, 3.0, 0.0}));
  f.look(0.3);
  MissionResult r;
  runTree(f, R"(<NavigateToPose goal="{dock}" radius="1.5" any_heading="true"/>)", 90.0, &r);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  EXPECT_LT((f.sim.pose().position() - f.ctx.inputs.dock.position()).norm(), 1.6) << f.eventsText();
}

TEST(NavigateToPose, APoseThatIsNotXYYawIsRejectedAtLoad) {
  MissionFixture f(oneRoom());
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="T">
      <NavigateToPose goal="4.5;3.0"/></BehaviorTree></root>)";
  try {
    f.factory.createTreeFromText(xml, "", missionBlackboard(f.ctx.inputs), &f.sim.clock(), "pose.xml");
    ADD_FAILURE() << "loaded";
  } catch (const bt::TreeLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("x;y;yaw"), std::string::npos) << e.what();
    EXPECT_EQ(e.line, 2);
  }
}

// ------------------------------------------------------------ ComputePathToPose, FollowPath

TEST(ComputePathToPose, WritesAPathThatFollowPathDrives) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  auto bb = runTree(f,
                    R"(<Sequence><ComputePathToPose goal="5.0;3.0;0.0" path="{path}"/>
                       <FollowPath path="{path}"/></Sequence>)",
                    60.0, &r);
  ASSERT_TRUE(bb->get("path").has_value()) << f.eventsText();
  const auto path = std::any_cast<skills::PlannedPath>(bb->get("path")->raw());
  EXPECT_GT(path.poses.size(), 2u);
  EXPECT_GT(path.id, 0);
  EXPECT_LT((f.sim.pose().position() - Vec2(5.0, 3.0)).norm(), 0.3) << f.eventsText();
  EXPECT_EQ(r.node_counts["FollowPath"].succeeded, 1);
}

TEST(ComputePathToPose, AGoalInAWallFailsWithItsCode) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  auto bb = runTree(f, R"(<ComputePathToPose goal="12.0;3.0;0.0" path="{path}"/>)", 1.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_EQ(stringEntry(*bb, "error_code"), "goal_blocked");
  EXPECT_FALSE(bb->get("path").has_value());
}

TEST(FollowPath, HaltedItStopsTheRobot) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  runTree(f,
          R"(<Sequence><ComputePathToPose goal="6.5;3.0;0.0" path="{path}"/>
               <Timeout msec="1500"><FollowPath path="{path}"/></Timeout></Sequence>)",
          10.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_EQ(r.node_counts["FollowPath"].halted, 1);
  EXPECT_EQ(f.ctx.navigator.status(), skills::Navigator::Status::kIdle);
  EXPECT_LT(f.sim.pose().x, 6.0) << "stopped on the way";
}

TEST(FollowPath, ANewPathWhileFollowingIsAReplan) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  runTree(f,
          R"(<PipelineSequence>
               <RateController hz="1.0"><ComputePathToPose goal="7.0;3.0;0.0" path="{path}"/></RateController>
               <FollowPath path="{path}"/>
             </PipelineSequence>)",
          60.0, &r);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  EXPECT_GE(r.node_counts["ComputePathToPose"].started, 3) << "re-planned at 1 Hz over a drive of seconds";
  EXPECT_EQ(r.node_counts["FollowPath"].started, 1) << "one navigation, its path replaced";
  EXPECT_GE(f.ctx.navigator.totalReplans(), 2);
  EXPECT_LT((f.sim.pose().position() - Vec2(7.0, 3.0)).norm(), 0.3);
}

// ------------------------------------------------------------ SelectSearchViewpoint

TEST(SelectSearchViewpoint, LooksFromEveryViewpointForAGoneTrolleyThenSaysSearched) {
  MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
  f.look(0.3);
  const std::string search = R"(
    <KeepRunningUntilFailure>
      <Sequence>
        <SelectSearchViewpoint goal="{g}"/>
        <ForceSuccess><NavigateToPose goal="{g}" radius="1.5" any_heading="true"/></ForceSuccess>
      </Sequence>
    </KeepRunningUntilFailure>)";
  // Nothing gone: nothing to look for, and the robot stays.
  MissionResult r;
  auto bb = runTree(f, search, 60.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing");
  EXPECT_LT((f.sim.pose().position() - Vec2(3.0, 3.0)).norm(), 0.05);
  // Gone, but the LiDAR never saw it though the camera saw it near (a
  // false detection?): not looked for.
  {
    MissionFixture h(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
    h.look(0.3);
    const std::vector<int> phantom = h.see({{4.5, 4.5, 0.0}});
    ASSERT_EQ(phantom.size(), 1u);
    h.ctx.trolleys.setState(phantom[0], skills::KnownTrolley::State::kGone, h.ctx.now, "tested");
    h.ctx.trolleys.find(phantom[0])->lidar_looked = true;
    bb = runTree(h, search, 60.0, &r);
    EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing");
    EXPECT_EQ(r.node_counts["NavigateToPose"].started, 0);
  }
  // A trolley seen, then gone: the robot looks from each viewpoint once.
  const std::vector<int> seen = f.see({{4.5, 4.5, 0.0}});
  ASSERT_EQ(seen.size(), 1u);
  f.ctx.trolleys.setState(seen[0], skills::KnownTrolley::State::kGone, f.ctx.now, "tested");
  f.ctx.trolleys.find(seen[0])->lidar_seen = true;  // the LiDAR saw it while the camera did: moved
  bb = runTree(f, search, 300.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "searched") << f.eventsText();
  const std::string events = f.eventsText();
  const size_t at = events.find("searching from ");
  ASSERT_NE(at, std::string::npos) << events;
  const int planned = std::stoi(events.substr(at + 15));
  EXPECT_GE(planned, 1);
  EXPECT_NE(events.find("searched from all " + std::to_string(planned) + " viewpoints"), std::string::npos) << events;
  EXPECT_GE(r.node_counts["NavigateToPose"].started, 1) << events;
  EXPECT_LE(r.node_counts["NavigateToPose"].started, planned) << "one look from each, at most" << events;
  EXPECT_GT(r.distance, 1.0);
  // A search done is not done again while no other trolley goes.
  bb = runTree(f, search, 300.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "searched");
  EXPECT_EQ(r.node_counts["NavigateToPose"].started, 0);
  // max_time: the search ends that long after it began, viewpoints left.
  f.ctx.search = TrolleySearch{};  // a new search, for a trolley gone after the last scan (all the floor to search)
  f.ctx.trolleys.find(seen[0])->gone_at = f.ctx.now + 1.0;
  std::string brief = search;
  brief.replace(brief.find("goal=\"{g}\"/>"), 13, "goal=\"{g}\" max_time=\"0\"/>");
  bb = runTree(f, brief, 300.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "searched");
  EXPECT_NE(f.eventsText().find("searched for 0 s from 1 of"), std::string::npos) << f.eventsText();
  // A trolley the camera confirms during the search (one stands in the east
  // room, out of the camera's range from the start): the one moved, found
  // again under a new id; the search ends there.
  hw::sim::World w = testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0});
  w.trolleys.push_back({{10.0, 1.5, M_PI / 2}});
  MissionFixture g(std::move(w));
  g.look(0.3);
  const std::vector<int> gone = g.see({{4.5, 4.5, 0.0}});
  ASSERT_EQ(gone.size(), 1u);
  g.ctx.trolleys.setState(gone[0], skills::KnownTrolley::State::kGone, g.ctx.now, "tested");
  g.ctx.trolleys.find(gone[0])->lidar_seen = true;
  bb = runTree(g, search, 300.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing") << g.eventsText();
  ASSERT_EQ(g.ctx.trolleys.trolleys().size(), 2u) << g.eventsText();
  EXPECT_LT((g.ctx.trolleys.trolleys()[1].pose.position() - Vec2(10.0, 1.5)).norm(), 0.5);
  EXPECT_EQ(g.eventsText().find("searched from all"), std::string::npos) << g.eventsText();
}

/// A trolley seen at (4.5, 4.5) that the LiDAR saw too, then gone, and the
/// mission's search for it planned `ago` seconds before now with these
/// viewpoints (as a resumed mission has it from its journal).
void searchPlannedFor(MissionFixture& f, std::vector<Vec2> viewpoints, std::vector<char> looked, double ago = 0.0) {
  f.look(0.3);
  const std::vector<int> seen = f.see({{4.5, 4.5, 0.0}});
  ASSERT_EQ(seen.size(), 1u);
  f.ctx.trolleys.setState(seen[0], skills::KnownTrolley::State::kGone, f.ctx.now, "tested");
  f.ctx.trolleys.find(seen[0])->lidar_seen = true;  // the LiDAR saw it while the camera did: moved
  f.ctx.search.planned_for = 1;
  f.ctx.search.planned_at = f.ctx.now - ago;
  f.ctx.search.missing = 1;
  f.ctx.search.viewpoints = std::move(viewpoints);
  f.ctx.search.looked = std::move(looked);
}

// A resumed mission (its search restored by the journal) goes on with the
// search: the viewpoints not yet looked from, no new plan.
TEST(SelectSearchViewpoint, ASearchTheMissionCarriesGoesOnWhereItStopped) {
  MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
  searchPlannedFor(f, {{5.0, 3.0}, {9.0, 3.0}, {10.0, 4.0}}, {1, 0, 1});
  if (HasFatalFailure()) return;
  MissionResult r;
  auto bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 1.0, &r);
  ASSERT_TRUE(bb->get("g").has_value()) << f.eventsText();
  EXPECT_EQ(std::any_cast<Pose2>(bb->get("g")->raw()).position(), Vec2(9.0, 3.0));
  EXPECT_EQ(f.eventsText().find("searching from"), std::string::npos) << "not planned again: " << f.eventsText();
  EXPECT_EQ(f.ctx.search.looked, (std::vector<char>{1, 1, 1}));
  bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 1.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "searched");
  EXPECT_NE(f.eventsText().find("searched from all 3 viewpoints"), std::string::npos) << f.eventsText();
}

// A trolley confirmed during the search ends it as the moved one found
// again only when the LiDAR saw it too: a camera's false positive against a
// wall (office seed 6 with every fault) does not.
TEST(SelectSearchViewpoint, OnlyATrolleyTheLidarSawEndsTheSearch) {
  for (const bool camera_only : {false, true}) {
    // With the camera alone (manipulation.gone_returns 0) the LiDAR is not
    // asked: every trolley confirmed counts.
    skills::SkillsOptions o;
    if (camera_only) o.manipulation.gone_returns = 0;
    MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}), o);
    searchPlannedFor(f, {{9.0, 3.0}, {10.0, 4.0}}, {0, 0}, 1.0);
    if (HasFatalFailure()) return;
    const std::vector<int> later = f.see({{2.0, 1.5, 0.0}});
    ASSERT_EQ(later.size(), 1u);
    skills::KnownTrolley* k = f.ctx.trolleys.find(later[0]);
    ASSERT_GT(k->first_seen, f.ctx.search.planned_at);
    k->lidar_seen = false;
    MissionResult r;
    auto bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 1.0, &r);
    if (camera_only) {
      EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing") << f.eventsText();
      continue;
    }
    EXPECT_TRUE(bb->get("g").has_value()) << "the search goes on: " << f.eventsText();
    k->lidar_seen = true;
    bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 1.0, &r);
    EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing") << f.eventsText();
    // Delivered (the LiDAR's word aside) it counts too.
    k->lidar_seen = false;
    f.ctx.trolleys.setState(k->id, skills::KnownTrolley::State::kCollected, f.ctx.now);
    bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 1.0, &r);
    EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing") << f.eventsText();
  }
}

// A trolley confirmed after the gone one was last seen, standing on floor
// the map had seen bare (someone put it there), is the gone one found again
// under a new id, search or no search: office seed 8 (stop 51) searched 600 s
// for a trolley found again 13 s after it went. One that stood where it is
// all along is not, nor one put there but seen before the gone one was last,
// nor one that stands by a trolley the robot gave up (and put down itself).
TEST(SelectSearchViewpoint, ATrolleyPutOnFloorSeenBareIsTheGoneOneFoundAgain) {
  using Arrival = skills::KnownTrolley::Arrival;
  for (const int variant : {0, 1, 2, 3}) {
    SCOPED_TRACE(variant);
    MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
    f.look(0.3);
    const std::vector<int> gone = f.see({{4.5, 4.5, 0.0}});
    ASSERT_EQ(gone.size(), 1u);
    f.ctx.trolleys.setState(gone[0], skills::KnownTrolley::State::kGone, f.ctx.now, "tested");
    f.ctx.trolleys.find(gone[0])->lidar_seen = true;  // moved, not a false detection
    const double last_seen = f.ctx.trolleys.find(gone[0])->last_seen;
    f.look(0.3);
    const std::vector<int> later = f.see({{2.0, 1.5, 0.0}});
    ASSERT_EQ(later.size(), 1u);
    skills::KnownTrolley* k = f.ctx.trolleys.find(later[0]);
    ASSERT_GT(k->first_seen, last_seen);
    k->lidar_seen = true;
    k->arrival = variant == 1 ? Arrival::kStood : Arrival::kPut;
    if (variant == 2) k->first_seen = last_seen - 1.0;  // there before the gone one went
    if (variant == 3) {  // beside a trolley the robot gave up, and so put down there itself
      const std::vector<int> given_up = f.see({{3.2, 1.5, 0.0}});  // 1.2 m off
      ASSERT_EQ(given_up.size(), 1u);
      ASSERT_NE(given_up[0], later[0]);
      f.ctx.trolleys.setState(given_up[0], skills::KnownTrolley::State::kFailed, f.ctx.now, "tested");
    }
    MissionResult r;
    auto bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 30.0, &r);
    if (variant == 0) {
      EXPECT_EQ(stringEntry(*bb, "error_code"), "nothing_missing") << f.eventsText();
      EXPECT_NE(stringEntry(*bb, "error_msg").find("found again"), std::string::npos);
      EXPECT_EQ(f.eventsText().find("searching from"), std::string::npos) << f.eventsText();
    } else {
      EXPECT_TRUE(bb->get("g").has_value()) << f.eventsText();
      EXPECT_NE(f.eventsText().find("1 trolley(s) gone and not found again: searching from"), std::string::npos)
          << f.eventsText();
    }
  }
}

// The search looks only where the LiDAR has not seen the floor from near
// since the trolley went: floor seen since would have shown it (terminal
// seeds 1, 3, 9 and 10, stop 53: 600 s searches over floor seen since, for
// trolleys delivered under new ids). Three variants after the trolley in the
// west room went gone: no scan since (both rooms to search), a look around
// the west room (the east room left), a look from each room (nowhere left).
TEST(SelectSearchViewpoint, SearchesOnlyTheFloorTheLidarHasNotSeenFromNearSinceTheTrolleyWent) {
  std::vector<size_t> counts;
  for (const int looks : {0, 1, 2}) {
    SCOPED_TRACE(looks);
    MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
    // Placed there (twice: the second leaves the base at rest), then a look.
    auto lookFrom = [&](const Pose2& p) {
      ASSERT_TRUE(f.sim.stepTo(p));
      ASSERT_TRUE(f.sim.stepTo(p));
      f.look(0.3);
    };
    lookFrom({9.0, 3.0, 0.0});
    lookFrom({3.0, 3.0, 0.0});
    const std::vector<int> seen = f.see({{4.5, 4.5, 0.0}});
    ASSERT_EQ(seen.size(), 1u);
    f.ctx.trolleys.find(seen[0])->lidar_seen = true;  // moved, not a false detection
    f.ctx.trolleys.setState(seen[0], skills::KnownTrolley::State::kGone, f.ctx.now, "tested");
    EXPECT_EQ(f.ctx.trolleys.find(seen[0])->gone_at, f.ctx.now);
    f.look(1.0);  // scans from the west room since the going...
    if (looks == 0) f.ctx.trolleys.find(seen[0])->gone_at = f.ctx.now + 0.01;  // ...before it here: none since
    if (looks == 2) lookFrom({9.0, 3.0, 0.0});
    MissionResult r;
    if (looks == 2) {
      // Within settle_time (30 s) of the going: someone may still have been
      // pushing it, and the floor is searched all the same.
      auto settling = runTree(f, R"(<SelectSearchViewpoint goal="{g}"/>)", 1.0, &r);
      EXPECT_TRUE(settling->get("g").has_value()) << f.eventsText();
      f.ctx.search = TrolleySearch{};
    }
    auto bb = runTree(f, R"(<SelectSearchViewpoint goal="{g}" settle_time="0"/>)", 30.0, &r);
    if (looks == 2) {
      EXPECT_EQ(stringEntry(*bb, "error_code"), "searched") << f.eventsText();
      EXPECT_NE(f.eventsText().find("nowhere left to search"), std::string::npos) << f.eventsText();
      EXPECT_FALSE(bb->get("g").has_value());
      continue;
    }
    ASSERT_TRUE(bb->get("g").has_value()) << f.eventsText();
    EXPECT_NE(f.eventsText().find("searching from"), std::string::npos) << f.eventsText();
    counts.push_back(f.ctx.search.viewpoints.size());
    if (looks == 1) {  // the west room seen since: from the east room or its door
      for (const Vec2& v : f.ctx.search.viewpoints) EXPECT_GT(v.x(), 4.5) << v.transpose();
    }
  }
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_LT(counts[1], counts[0]) << "the west room seen since needs no viewpoint of its own";
}

// The viewpoints are taken by driving plus near_seen_weight × distance from
// where the gone trolley was seen: one by the robot but far from it waits.
TEST(SelectSearchViewpoint, LooksNearWhereTheGoneTrolleyWasSeenFirst) {
  for (const double weight : {0.0, 2.0}) {
    MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
    // 2.1 m from the robot and 4.2 m from where the trolley was; 3.4 m and 1.5 m.
    searchPlannedFor(f, {{1.5, 1.5}, {6.0, 4.5}}, {0, 0});
    if (HasFatalFailure()) return;
    MissionResult r;
    const std::string node =
        "<SelectSearchViewpoint goal=\"{g}\" near_seen_weight=\"" + std::to_string(weight) + "\"/>";
    auto bb = runTree(f, node, 1.0, &r);
    ASSERT_TRUE(bb->get("g").has_value()) << f.eventsText();
    EXPECT_EQ(std::any_cast<Pose2>(bb->get("g")->raw()).position(), weight == 0.0 ? Vec2(1.5, 1.5) : Vec2(6.0, 4.5))
        << "weight " << weight;
  }
  MissionFixture f(oneRoom());
  try {
    f.factory.createTreeFromText(R"(<root BTCPP_format="4"><BehaviorTree ID="T">
        <SelectSearchViewpoint goal="{g}" near_seen_weight="-1"/></BehaviorTree></root>)",
                                 "", missionBlackboard(f.ctx.inputs), &f.sim.clock(), "search.xml");
    ADD_FAILURE() << "loaded";
  } catch (const bt::TreeLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("near_seen_weight must be in [0, 100], got -1"), std::string::npos)
        << e.what();
  }
}

// ------------------------------------------------------------ ComputeViewpoint

TEST(ComputeViewpoint, AFrontierBehindADoorIsSeenFromAnOpenPose) {
  MissionFixture f(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
  f.look(0.3);
  const world_model::Frontier* behind = testsupport::frontierBeyond(f.ctx.mapper.map(), 6.6);
  ASSERT_NE(behind, nullptr);
  const Vec2 point = behind->target;  // the map changes as the robot drives
  MissionResult r;
  auto bb = runTree(f, R"(<Sequence><ComputeViewpoint viewpoint="{v}"/><NavigateToPose goal="{v}"/></Sequence>)", 60.0,
                    &r, [&](bt::Blackboard& b) { b.set("target", bt::Any(frontierTarget(point, {}))); });
  ASSERT_TRUE(bb->get("v").has_value()) << f.eventsText();
  const Pose2 v = std::any_cast<Pose2>(bb->get("v")->raw());
  // Within range of the footprint's middle; the pose is the rear axle's (up to half a body behind).
  EXPECT_LE((v.position() - point).norm(), f.skills.navigation.viewpoint_range + 0.6);
  EXPECT_LT((f.sim.pose().position() - v.position()).norm(), 0.3) << "NavigateToPose drove there: " << f.eventsText();
  // Off (viewpoint_range 0): no viewpoint, with its code.
  skills::SkillsOptions off;
  off.navigation.viewpoint_range = 0.0;
  MissionFixture g(testsupport::twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}), off);
  g.look(0.3);
  bb = runTree(g, "<ComputeViewpoint viewpoint=\"{v}\"/>", 1.0, &r,
               [&](bt::Blackboard& b) { b.set("target", bt::Any(frontierTarget(point, {}))); });
  EXPECT_EQ(stringEntry(*bb, "error_code"), "no_viewpoint");
}

// ------------------------------------------------------------ TargetExplored, GiveUpTarget

TEST(TargetExplored, FollowsTheFrontiersNearTheTarget) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  ASSERT_FALSE(f.ctx.mapper.map().frontiers.empty());
  const Vec2 open = f.ctx.mapper.map().frontiers[0].target;
  MissionResult r;
  runTree(f, "<TargetExplored/>", 1.0, &r, [&](bt::Blackboard& b) {
    b.set("target", bt::Any(frontierTarget(open, {1.5, 3.0, 0.0})));
  });
  EXPECT_EQ(r.outcome, "gave_up") << "a frontier is still there";
  runTree(f, "<TargetExplored/>", 1.0, &r, [&](bt::Blackboard& b) {
    b.set("target", bt::Any(frontierTarget({2.0, 3.0}, {1.5, 3.0, 0.0})));
  });
  EXPECT_NE(r.outcome, "gave_up") << "no frontier near the robot's own spot";
}

TEST(GiveUpTarget, TheSelectionSkipsItFromThenOn) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  const skills::Target t = f.select();
  ASSERT_EQ(t.kind, skills::TargetKind::kFrontier);
  MissionResult r;
  runTree(f, R"(<GiveUpTarget reason="tested"/>)", 1.0, &r, [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
  EXPECT_TRUE(f.ctx.memory.frontierGivenUp(t.point));
  EXPECT_NE(f.eventsText().find("tested, not selected again"), std::string::npos) << f.eventsText();
  const skills::Target next = f.select();
  EXPECT_TRUE(next.kind == skills::TargetKind::kNone || (next.point - t.point).norm() >= 1.0);
}

// ------------------------------------------------------------ trolleys: in view, confirmed, given up

TEST(TrolleyInView, OnlyWithAnEmptyGripper) {
  // A trolley straight ahead: the camera confirms it at the first period.
  MissionFixture f(oneRoom({{5.0, 3.0, 0.0}}, 12.0, 6.0));
  MissionResult r;
  runTree(f, "<Sequence><Sleep msec=\"200\"/><TrolleyInView/></Sequence>", 2.0, &r);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  // Holding one, the camera's view is blocked by it: nothing is in view.
  f.ctx.held_trolley = 0;
  runTree(f, "<Sequence><Sleep msec=\"200\"/><TrolleyInView/></Sequence>", 2.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
}

TEST(MarkTrolleyFailed, PutsAFailedApproachOffThenGivesItUp) {
  MissionFixture f(oneRoom());
  f.look(0.2);
  f.see({{6.0, 3.0, 0.0}});
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
  skills::KnownTrolley* k = f.ctx.trolleys.find(f.ctx.trolleys.trolleys()[0].id);
  skills::Target t;
  t.kind = skills::TargetKind::kTrolley;
  t.id = k->id;
  for (int i = 0; i <= f.skills.selection.max_deferrals; ++i) {
    k->reason = "approach failed: tested";
    MissionResult r;
    runTree(f, "<MarkTrolleyFailed/>", 1.0, &r, [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
    EXPECT_EQ(k->state == skills::KnownTrolley::State::kFailed, i == f.skills.selection.max_deferrals) << i;
  }
  // A grasp that failed is put off too (put_off_failed_grasp, by default);
  // with the port false it is given up at once.
  f.see({{3.0, 1.5, 0.0}});
  skills::KnownTrolley* g = f.ctx.trolleys.find(f.ctx.trolleys.trolleys().back().id);
  g->reason = "grasp failed: tested";
  t.id = g->id;
  MissionResult r;
  runTree(f, "<MarkTrolleyFailed/>", 1.0, &r, [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
  EXPECT_EQ(g->state, skills::KnownTrolley::State::kSeen);
  EXPECT_EQ(f.ctx.memory.trolleyDeferrals(g->id), 1);
  f.see({{8.0, 4.5, 0.0}});
  skills::KnownTrolley* h = f.ctx.trolleys.find(f.ctx.trolleys.trolleys().back().id);
  ASSERT_NE(h, g);
  h->reason = "grasp failed: tested";
  t.id = h->id;
  runTree(f, "<MarkTrolleyFailed put_off_failed_grasp=\"false\"/>", 1.0, &r,
          [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
  EXPECT_EQ(h->state, skills::KnownTrolley::State::kFailed);
  EXPECT_EQ(f.ctx.memory.trolleyDeferrals(h->id), 0);
}

TEST(MarkTrolleyFailed, AHeldTrolleyIsPutDownOnlyOnceTheRobotStandsStill) {
  // Holding a trolley at 0.7 m/s when the return is given up (office seed 3
  // with every fault): let go of at once, the trolley stood at the bumper
  // and the rolling robot hit it. A return that failed puts the trolley off
  // (put down, a seen trolley again, gone back for later: the load hid the
  // floor ahead); with put_off_failed_return="false" it is given up.
  for (const bool put_off : {true, false}) {
    const RobotModel model;
    const Pose2 start{2.0, 3.0, 0.0};
    const Pose2 trolley{start.x + model.gripper.offset + model.gripper.handle_to_centre, start.y, 0.0};
    MissionFixture f(oneRoom({trolley}, 14.0, 6.0, start));
    ASSERT_TRUE(f.sim.grasp().success);
    f.see({trolley});
    ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
    const int id = f.ctx.trolleys.trolleys()[0].id;
    f.ctx.trolleys.setState(id, skills::KnownTrolley::State::kHeld, f.ctx.now, "return failed: tested");
    f.ctx.takeHeld(id, trolley);
    for (int i = 0; i < 40; ++i) {  // 2 s at up to 0.7 m/s
      f.sim.command({0.7, 0.0});
      f.sim.step();
    }
    ASSERT_GT(f.sim.speed(), 0.6);
    f.ctx.state = {f.sim.pose(), f.sim.speed(), f.sim.steeringAngle()};
    skills::Target t;
    t.kind = skills::TargetKind::kTrolley;
    t.id = id;
    MissionResult r;
    runTree(f, std::string("<MarkTrolleyFailed put_off_failed_return=\"") + (put_off ? "true" : "false") + "\"/>", 5.0,
            &r, [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
    EXPECT_FALSE(f.ctx.holding());
    EXPECT_FALSE(f.sim.holdingTrolley());
    EXPECT_EQ(f.ctx.trolleys.find(id)->state,
              put_off ? skills::KnownTrolley::State::kSeen : skills::KnownTrolley::State::kFailed)
        << f.eventsText();
    EXPECT_EQ(f.ctx.memory.trolleyDeferrals(id), put_off ? 1 : 0);
    if (put_off) {
      EXPECT_NE(f.eventsText().find("put off for 60 s: return failed: tested"), std::string::npos);
    }
    EXPECT_TRUE(f.sim.collisions().empty()) << "the robot ran into the trolley it let go of";
    EXPECT_LT(std::abs(f.sim.speed()), 0.05);
  }
}

TEST(ExplorationComplete, SaysWhatIsLeft) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  MissionResult r;
  runTree(f, "<ExplorationComplete/>", 1.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_NE(f.eventsText().find("not complete: "), std::string::npos) << f.eventsText();
  MissionFixture g(oneRoom({}, 5.0, 4.0));
  g.look(0.5);
  runTree(g, "<ExplorationComplete/>", 1.0, &r);
  EXPECT_EQ(r.outcome, "complete") << g.eventsText();
}

// ------------------------------------------------------------ types across the blackboard, at load

/// The load error of `xml` against the mission's palette and inputs ("" when it loads).
std::string loadError(const std::string& xml) {
  MissionFixture f(oneRoom());
  try {
    f.factory.createTreeFromText(xml, "", missionBlackboard(f.ctx.inputs), &f.sim.clock(), "types.xml");
  } catch (const bt::TreeLoadError& e) {
    return e.what();
  }
  return "";
}

TEST(MissionTrees, AnEntryOfTheWrongTypeIsALoadError) {
  // {dock} is a pose, not a target.
  EXPECT_NE(loadError(R"(<root BTCPP_format="4"><BehaviorTree ID="T">
      <NavigateTo target="{dock}"/></BehaviorTree></root>)")
                .find("port 'target' expects a trolleybot::skills::Target but blackboard entry 'dock' holds a "
                      "trolleybot::Pose2"),
            std::string::npos);
  // SelectNextTarget's {target} is a target, not a pose; its {goal} is.
  EXPECT_NE(loadError(R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
      <SelectNextTarget target="{t}" target_kind="{k}"/><NavigateToPose goal="{t}"/></Sequence></BehaviorTree></root>)")
                .find("expects a trolleybot::Pose2 but blackboard entry 't' holds a trolleybot::skills::Target"),
            std::string::npos);
  EXPECT_EQ(loadError(R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
      <SelectNextTarget target="{t}" target_kind="{k}" goal="{g}"/><NavigateToPose goal="{g}"/></Sequence>
      </BehaviorTree></root>)"),
            "");
  // A literal on a SubTree port is parsed for the port that reads it.
  const std::string sub = R"(<root BTCPP_format="4" main_tree_to_execute="T">
      <BehaviorTree ID="Go"><NavigateToPose goal="{p}"/></BehaviorTree>
      <BehaviorTree ID="T"><SubTree ID="Go" p="1;2"/></BehaviorTree></root>)";
  EXPECT_NE(loadError(sub).find("reads blackboard entry 'p' = '1;2': a pose is \"x;y;yaw\""), std::string::npos)
      << loadError(sub);
}

TEST(MissionTrees, AnUnwrittenKeyBehindASubTreeRemapIsTheCallersLine) {
  const std::string xml = R"(<root BTCPP_format="4" main_tree_to_execute="T">
      <BehaviorTree ID="Go"><NavigateToPose goal="{p}"/></BehaviorTree>
      <BehaviorTree ID="T">
        <SubTree ID="Go" p="{goal}"/>
      </BehaviorTree></root>)";
  const std::string e = loadError(xml);
  EXPECT_NE(e.find("types.xml:4: T/Go: remap 'p' reads blackboard entry 'goal', which nothing writes before it"),
            std::string::npos)
      << e;
}

// ------------------------------------------------------------ InspectProposal

// A drive to a proposal's viewpoint that fails give_up_after times puts the
// proposal off (someone may stand in the way for a while: office seed 6
// rejected a trolley for good when a person stood at its viewpoint); it is
// rejected only when its selection.max_deferrals (2) are used up.
TEST(InspectProposal, FailedDrivesPutTheProposalOffBeforeTheyRejectIt) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.3);
  skills::Target t;
  t.kind = skills::TargetKind::kProposal;
  t.id = 7;
  t.point = {11.0, 3.0};
  t.goal = {12.0, 3.0, 0.0};  // the viewpoint inside the east wall: no drive gets there
  const std::string tree = R"(<InspectProposal target="{target}" give_up_after="1"/>)";
  auto set = [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); };
  MissionResult r;
  for (int k = 1; k <= 2; ++k) {
    runTree(f, tree, 5.0, &r, set);
    EXPECT_EQ(r.outcome, "gave_up") << f.eventsText();
    EXPECT_EQ(f.ctx.memory.proposalDeferrals(t.id), k) << f.eventsText();
    EXPECT_TRUE(f.ctx.memory.proposalPutOff(t.id, f.ctx.now)) << "put off for selection.defer_time (60 s)";
  }
  EXPECT_NE(f.eventsText().find("1 failed drive to its viewpoint, put off for 60 s"), std::string::npos)
      << f.eventsText();
  EXPECT_EQ(f.eventsText().find("unreachable, rejected"), std::string::npos) << f.eventsText();
  runTree(f, tree, 5.0, &r, set);
  EXPECT_NE(f.eventsText().find("unreachable, rejected"), std::string::npos) << f.eventsText();
}

// Boxed in (as in ExploreTarget.BoxedInTheRecoveryWaitsBeforeItTriesAgain),
// a failed drive is the robot's, not the proposal's: not counted against
// it (office seed 5, stop 55: five proposals took two failures each in 2 s,
// one of them a trolley).
TEST(InspectProposal, ADriveTheBoxedInRobotCannotStartIsNotCountedAgainstIt) {
  hw::sim::World w = oneRoom({}, 12.0, 6.0, Pose2{0.45, 3.0, 0.0});
  w.solids.push_back(hw::sim::Prism::box({1.75, 3.0}, {0.4, 2.0}, 0.0, 0.0, 1.0, hw::sim::PointClass::kObstacle));
  MissionFixture f(w);
  f.look(0.3);
  // The goal: the first pose on the known floor beside the box (the box
  // hides the rest) whose footprint keeps the margin and more.
  std::optional<Pose2> goal;
  for (double x = 0.6; x < 3.0 && !goal; x += 0.1)
    for (double y = 0.6; y < 5.4 && !goal; y += 0.1)
      if (std::abs(y - 3.0) > 1.0 &&
          f.ctx.navigator.freeSpace().clearance(f.ctx.mapper.map(), {x, y, 0.0}, false) > 0.15)
        goal = Pose2{x, y, 0.0};
  ASSERT_TRUE(goal.has_value());
  skills::Target t;
  t.kind = skills::TargetKind::kProposal;
  t.id = 7;
  t.point = goal->transform({1.0, 0.0});
  t.goal = *goal;
  MissionResult r;
  for (int k = 0; k < 3; ++k)
    runTree(f, R"(<InspectProposal target="{target}" give_up_after="1"/>)", 2.0, &r,
            [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); });
  EXPECT_EQ(r.outcome, "gave_up") << f.eventsText();
  EXPECT_NE(f.eventsText().find("not counted against it"), std::string::npos) << f.eventsText();
  EXPECT_EQ(f.ctx.memory.proposalDeferrals(t.id), 0) << f.eventsText();
  EXPECT_EQ(f.eventsText().find("unreachable, rejected"), std::string::npos) << f.eventsText();
}

// ------------------------------------------------------------ ReturnToDock, Release

TEST(ReturnToDock, EmptyHandedItFailsWithNotHolding) {
  MissionFixture f(oneRoom());
  f.look(0.2);
  MissionResult r;
  auto bb = runTree(f, "<ReturnToDock/>", 1.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_EQ(stringEntry(*bb, "error_code"), "not_holding");
  bb = runTree(f, "<Release/>", 1.0, &r);
  EXPECT_EQ(stringEntry(*bb, "error_code"), "not_holding");
}

// ------------------------------------------------------------ BackUp

TEST(BackUp, AgainstAWallThereIsNoRoom) {
  MissionFixture f(oneRoom({}, 9.0, 6.0, Pose2{0.45, 3.0, 0.0}));  // the rear overhang at the wall
  f.look(0.3);
  MissionResult r;
  auto bb = runTree(f, R"(<BackUp distance="1.0"/>)", 5.0, &r);
  EXPECT_EQ(r.outcome, "gave_up") << f.eventsText();
  EXPECT_EQ(stringEntry(*bb, "error_code"), "no_room");
}

TEST(BackUp, ReversesAsFarAsAsked) {
  MissionFixture f(oneRoom({}, 9.0, 6.0, Pose2{4.0, 3.0, 0.0}));
  f.look(0.3);
  MissionResult r;
  runTree(f, R"(<BackUp distance="1.0"/>)", 20.0, &r);
  EXPECT_NEAR(f.sim.pose().x, 3.0, 0.15) << f.eventsText();
  EXPECT_NEAR(f.sim.pose().y, 3.0, 0.1);
}

// With its back to the wall the robot drives on instead (the trees'
// recoveries: BackUp, else DriveOnHeading), as far as asked; facing the
// wall it has no room ahead.
TEST(DriveOnHeading, WithNoRoomBehindTheRecoveryDrivesOn) {
  MissionFixture f(oneRoom({}, 9.0, 6.0, Pose2{0.45, 3.0, 0.0}));
  f.look(0.3);
  MissionResult r;
  runTree(f, R"(<Fallback><BackUp distance="0.5"/><DriveOnHeading distance="0.5"/></Fallback>)", 20.0, &r);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  EXPECT_NEAR(f.sim.pose().x, 0.95, 0.15) << f.eventsText();
  EXPECT_NEAR(f.sim.pose().y, 3.0, 0.1);
  EXPECT_NE(f.eventsText().find("back-up: no room behind the robot"), std::string::npos) << f.eventsText();
  MissionFixture g(oneRoom({}, 9.0, 6.0, Pose2{7.8, 3.0, 0.0}));  // the bumper at the east wall
  g.look(0.3);
  auto bb = runTree(g, R"(<DriveOnHeading distance="1.0"/>)", 5.0, &r);
  EXPECT_EQ(r.outcome, "gave_up") << g.eventsText();
  EXPECT_EQ(stringEntry(*bb, "error_code"), "no_room");
}

// Boxed in (its back 0.1 m from a wall, a box 0.15 m ahead of the bumper,
// as when someone stands close behind it in a narrow place), ExploreTarget
// neither backs up nor drives on: it waits 2 s before it plans once more,
// instead of failing at once and being selected again at 4 Hz (office
// seed 6, stop 54: 55 failed navigations in 16 s until the person left).
TEST(ExploreTarget, BoxedInTheRecoveryWaitsBeforeItTriesAgain) {
  hw::sim::World w = oneRoom({}, 12.0, 6.0, Pose2{0.45, 3.0, 0.0});
  w.solids.push_back(hw::sim::Prism::box({1.75, 3.0}, {0.4, 2.0}, 0.0, 0.0, 1.0, hw::sim::PointClass::kObstacle));
  MissionFixture f(w);
  f.look(0.3);
  const std::string xml = std::string(R"(<root BTCPP_format="4" main_tree_to_execute="T"><include path=")") +
                          TROLLEYBOT_SOURCE_DIR +
                          R"(/trees/subtrees/explore_target.xml"/><BehaviorTree ID="T">
      <SubTree ID="ExploreTarget" target="{target}"/></BehaviorTree></root>)";
  bt::Blackboard::Ptr bb = missionBlackboard(f.ctx.inputs);
  ASSERT_FALSE(f.ctx.mapper.map().frontiers.empty()) << "the box hides the room's east end";
  bb->set("target", bt::Any(frontierTarget(f.ctx.mapper.map().frontiers[0].target, {8.0, 3.0, 0.0})));
  const double t0 = f.sim.clock().now();
  const MissionResult r =
      f.execute(std::make_unique<bt::Tree>(f.factory.createTreeFromText(xml, "", bb, &f.sim.clock())), 10.0);
  EXPECT_EQ(r.outcome, "gave_up") << r.reason << "\n" << f.eventsText();
  EXPECT_NE(f.eventsText().find("back-up: no room behind the robot"), std::string::npos) << f.eventsText();
  EXPECT_GE(f.sim.clock().now() - t0, 2.0) << "waited before the second try\n" << f.eventsText();
  EXPECT_LT((f.sim.pose().position() - Vec2(0.45, 3.0)).norm(), 0.05) << "it did not move";
}

// ------------------------------------------------------------ conditions

TEST(IsStuck, SucceedsOnlyAfterDurationWithinRadius) {
  MissionFixture f(oneRoom());
  MissionResult r;
  // Standing still: stuck after 2 s, not after 0.5 s of a 1 s run.
  runTree(f, R"(<Sequence><Sleep msec="1000"/><IsStuck radius="0.3" duration="2"/></Sequence>)", 5.0, &r);
  EXPECT_EQ(r.outcome, "gave_up") << f.eventsText();
  runTree(f, R"(<Sequence><Sleep msec="3000"/><IsStuck radius="0.3" duration="2"/></Sequence>)", 10.0, &r);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  EXPECT_NE(f.eventsText().find("stuck: not moved 0.3 m"), std::string::npos) << f.eventsText();
}

TEST(MotionHistory, StillSinceIsTheLastTimeTheRobotWasFartherThanTheRadius) {
  MotionHistory m;
  EXPECT_LT(m.stillSince(0.3), 0.0);
  m.add(0.0, {0, 0});
  m.add(1.0, {1, 0});
  m.add(2.0, {1.1, 0});
  m.add(3.0, {1.2, 0});
  EXPECT_EQ(m.stillSince(0.3), 0.0) << "at t=0 it was 1.2 m away";
  EXPECT_EQ(m.stillSince(2.0), 0.0) << "never farther than 2 m: since the first sample";
  EXPECT_EQ(m.stillSince(0.15), 1.0);
}

TEST(MissionTimeElapsed, SucceedsOnceTheMissionHasRunThatLong) {
  MissionFixture f(oneRoom());
  MissionResult r;
  runTree(f, R"(<Sequence><Sleep msec="1500"/><MissionTimeElapsed seconds="1.0"/></Sequence>)", 5.0, &r);
  EXPECT_NE(r.outcome, "gave_up");
  runTree(f, R"(<Sequence><Sleep msec="500"/><MissionTimeElapsed seconds="1.0"/></Sequence>)", 5.0, &r);
  EXPECT_EQ(r.outcome, "gave_up") << "the time counts from each mission's own start";
}

TEST(LogEvent, AddsItsMessageToTheEvents) {
  MissionFixture f(oneRoom());
  MissionResult r;
  runTree(f, R"(<LogEvent message="budget used up"/>)", 1.0, &r);
  EXPECT_NE(f.eventsText().find("budget used up"), std::string::npos) << f.eventsText();
}

TEST(IsTargetKind, MatchesTheKindGiven) {
  MissionFixture f(oneRoom());
  MissionResult r;
  auto kind = [](const char* k) { return [k](bt::Blackboard& b) { b.set("target_kind", bt::Any(std::string(k))); }; };
  runTree(f, R"(<IsTargetKind kind="proposal"/>)", 1.0, &r, kind("proposal"));
  EXPECT_NE(r.outcome, "gave_up");
  runTree(f, R"(<IsTargetKind kind="proposal"/>)", 1.0, &r, kind("frontier"));
  EXPECT_EQ(r.outcome, "gave_up");
}

TEST(TrolleySlipped, OncePerSlipUpToMaxSlips) {
  MissionFixture f(oneRoom());
  f.look(0.2);
  f.see({{6.0, 3.0, 0.0}});
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
  skills::KnownTrolley* k = f.ctx.trolleys.find(f.ctx.trolleys.trolleys()[0].id);
  skills::Target t;
  t.kind = skills::TargetKind::kTrolley;
  t.id = k->id;
  auto put = [&](bt::Blackboard& b) { b.set("target", bt::Any(t)); };
  const std::string node = "<TrolleySlipped max_slips=\"2\"/>";
  MissionResult r;
  // No slip: FAILURE.
  runTree(f, node, 1.0, &r, put);
  EXPECT_EQ(r.outcome, "gave_up");
  // A slip (as the executive marks it): SUCCESS once, then FAILURE again.
  k->slips = 1;
  k->slipped = true;
  runTree(f, node, 1.0, &r, put);
  EXPECT_NE(r.outcome, "gave_up") << f.eventsText();
  EXPECT_FALSE(k->slipped);
  runTree(f, node, 1.0, &r, put);
  EXPECT_EQ(r.outcome, "gave_up");
  // One slip more than max_slips: FAILURE, and the trolley's reason says why.
  k->slips = 3;
  k->slipped = true;
  runTree(f, node, 1.0, &r, put);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_NE(k->reason.find("slipped out of the gripper 3 times"), std::string::npos) << k->reason;
}

TEST(IsHolding, FollowsTheGripper) {
  MissionFixture f(oneRoom());
  MissionResult r;
  runTree(f, "<IsHolding/>", 1.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
  f.ctx.held_trolley = 0;
  runTree(f, "<Inverter><IsHolding/></Inverter>", 1.0, &r);
  EXPECT_EQ(r.outcome, "gave_up");
}

// ------------------------------------------------------------ the gripper as an action

/// The simulator with a gripper that takes `polls` control periods: what a
/// real gripper does, through hw::Robot's start / poll / cancel.
class SlowGripper : public hw::Robot {
 public:
  SlowGripper(hw::sim::Simulator& sim, int polls) : sim_(sim), polls_(polls) {}
  const Clock& clock() const override { return sim_.clock(); }
  Pose2 pose() const override { return sim_.pose(); }
  double speed() const override { return sim_.speed(); }
  double steeringAngle() const override { return sim_.steeringAngle(); }
  std::optional<Scan> pollScan() override { return sim_.pollScan(); }
  std::vector<hw::TrolleyDetection> detections() override { return sim_.detections(); }
  void command(const hw::Command& c) override { sim_.command(c); }
  hw::GraspResult grasp() override { return sim_.grasp(); }
  bool release() override { return sim_.release(); }
  bool holdingTrolley() const override { return sim_.holdingTrolley(); }
  void step() override { sim_.step(); }
  void startGrasp() override {
    left_ = polls_;
    state_ = {hw::GripperStatus::State::kRunning, ""};
  }
  hw::GripperStatus pollGripper() override {
    if (state_.state == hw::GripperStatus::State::kRunning && --left_ <= 0) {
      const hw::GraspResult r = sim_.grasp();
      state_ = {r.success ? hw::GripperStatus::State::kSucceeded : hw::GripperStatus::State::kFailed, r.reason};
    }
    return state_;
  }
  void cancelGripper() override {
    ++cancels;
    state_ = {};
  }
  int cancels = 0;

 private:
  hw::sim::Simulator& sim_;
  int polls_;
  int left_ = 0;
  hw::GripperStatus state_;
};

/// The robot at the grasp pose of a trolley, with a gripper of `polls` periods.
struct SlowGripperMission {
  explicit SlowGripperMission(int polls)
      : f(oneRoom({{8.0, 3.0, 0.0}}, 12.0, 6.0,
                  Pose2{8.0 - RobotModel().gripper.offset - RobotModel().gripper.handle_to_centre, 3.0, 0.0})),
        robot(f.sim, polls),
        ctx(robot, f.robot, f.world_model, f.skills, f.ctx.inputs) {
    registerMissionNodes(factory, &ctx);
  }
  MissionResult run(const std::string& body, double seconds) {
    const std::string xml =
        "<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Sequence>"
        "<SelectNextTarget kinds=\"trolley\" target=\"{target}\" target_kind=\"{k}\"/>" +
        body + "</Sequence></BehaviorTree></root>";
    tree =
        std::make_unique<bt::Tree>(factory.createTreeFromText(xml, "", missionBlackboard(ctx.inputs), &f.sim.clock()));
    ExecutiveOptions o;
    o.max_sim_time = seconds;
    o.progress_period = 0.0;
    Executive exec(ctx, *tree, o);
    return exec.run();
  }
  MissionFixture f;
  SlowGripper robot;
  MissionContext ctx;
  bt::BehaviorTreeFactory factory;
  std::unique_ptr<bt::Tree> tree;
};

TEST(Grasp, RunsUntilTheGripperIsDone) {
  SlowGripperMission m(20);  // one second at 20 Hz
  const double t0 = m.f.sim.clock().now();
  const MissionResult r = m.run("<Grasp target=\"{target}\"/>", 10.0);
  EXPECT_EQ(r.outcome, "incomplete");
  EXPECT_TRUE(m.ctx.holding());
  EXPECT_TRUE(m.f.sim.holdingTrolley());
  EXPECT_GE(r.sim_time, 0.9) << "the tree waited for the gripper";
  EXPECT_GE(m.f.sim.clock().now() - t0, 0.9);
  EXPECT_EQ(m.robot.cancels, 0);
}

TEST(Grasp, HaltedItCancelsTheGripper) {
  SlowGripperMission m(200);  // ten seconds
  const MissionResult r = m.run("<Timeout msec=\"1000\"><Grasp target=\"{target}\"/></Timeout>", 10.0);
  EXPECT_EQ(r.outcome, "gave_up");
  EXPECT_EQ(m.robot.cancels, 1);
  EXPECT_FALSE(m.ctx.holding());
  EXPECT_FALSE(m.f.sim.holdingTrolley());
}

}  // namespace
}  // namespace trolleybot::nodes

namespace trolleybot::nodes {
namespace {

// ------------------------------------------------------------ the executive's sink

/// Records what the executive and the nodes say.
struct RecordingSink : EventSink {
  void event(double, const std::string& what) override { events.push_back(what); }
  void progress(const std::string& line) override { progress_lines.push_back(line); }
  bool tracing() const override { return true; }
  void trace(const std::string& line) override { traces.push_back(line); }
  std::vector<std::string> events, progress_lines, traces;
};

TEST(Executive, SaysNothingWithoutASinkAndEverythingThroughOne) {
  const std::string xml = R"(<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
      <SelectNextTarget kinds="frontier" target="{target}" target_kind="{k}"/>
      <NavigateTo target="{target}"/><LogEvent message="arrived"/></Sequence></BehaviorTree></root>)";
  auto once = [&](EventSink* sink, std::string* out) {
    MissionFixture f(oneRoom({}, 12.0, 6.0));
    auto tree = std::make_unique<bt::Tree>(
        f.factory.createTreeFromText(xml, "", missionBlackboard(f.ctx.inputs), &f.sim.clock()));
    ExecutiveOptions o;
    o.max_sim_time = 60.0;
    o.progress_period = 1.0;
    o.sink = sink;
    testing::internal::CaptureStdout();
    testing::internal::CaptureStderr();
    Executive exec(f.ctx, *tree, o);
    const MissionResult r = exec.run();
    *out = testing::internal::GetCapturedStdout() + testing::internal::GetCapturedStderr();
    return r;
  };
  std::string quiet, loud;
  const MissionResult a = once(nullptr, &quiet);
  RecordingSink sink;
  const MissionResult b = once(&sink, &loud);
  EXPECT_EQ(quiet, "") << "library code printed without a sink";
  EXPECT_EQ(loud, "") << "the sink gets it all, nothing goes to the terminal";
  EXPECT_EQ(a.sim_time, b.sim_time) << "a sink changes nothing the mission decides";
  EXPECT_NE(std::find(sink.events.begin(), sink.events.end(), "arrived"), sink.events.end());
  EXPECT_GE(sink.progress_lines.size(), 1u);
  bool selected = false, state = false;
  for (const std::string& t : sink.traces) {
    selected = selected || t.rfind("select t=", 0) == 0;
    state = state || t.rfind("state t=", 0) == 0;
  }
  EXPECT_TRUE(selected && state) << sink.traces.size() << " traces";
}

}  // namespace
}  // namespace trolleybot::nodes
