// The mission's skills on the fixture library (tests/support/mission_fixture.h):
// the trolley registry, target selection and the navigator.

#include <gtest/gtest.h>

#include <cmath>

#include "skills/trolley_registry.h"
#include "tests/support/mission_fixture.h"

namespace trolleybot::skills {
namespace {

using testsupport::MissionFixture;
using testsupport::oneRoom;
using testsupport::twoRooms;

TEST(TrolleyRegistry, MatchesDetectionsAndConfirmsTheProposalUnderThem) {
  ManipulationOptions one;
  one.min_sightings = 1;
  TrolleyRegistry reg(one);
  world_model::TrackedProposal p;
  p.id = 7;
  p.centroid = {3.1, 2.0};
  auto o = reg.observe({{3.0, 2.0, 0.1}}, 1.0, {p});
  ASSERT_EQ(reg.trolleys().size(), 1u);
  ASSERT_EQ(o.confirmed.size(), 1u);
  EXPECT_EQ(o.confirmed[0].second, 7);
  EXPECT_EQ(reg.trolleys()[0].proposal, 7);
  // A second sighting nearby is the same trolley, averaged; a far one is new.
  o = reg.observe({{3.1, 2.1, 0.2}, {8.0, 1.0, 0.0}}, 2.0, {});
  ASSERT_EQ(reg.trolleys().size(), 2u);
  EXPECT_NEAR(reg.trolleys()[0].pose.x, 3.05, 1e-9);
  EXPECT_NEAR(reg.trolleys()[0].pose.yaw, 0.15, 1e-6);
  EXPECT_EQ(o.in_view.size(), 2u);
  // A collected trolley seen again changes nothing and is not in view.
  reg.setState(reg.trolleys()[0].id, KnownTrolley::State::kCollected, 3.0);
  o = reg.observe({{3.0, 2.0, 0.0}}, 4.0, {});
  EXPECT_EQ(reg.trolleys().size(), 2u);
  EXPECT_TRUE(o.in_view.empty());
}

// Terminal seed 4 (stop 52): a trolley seen for 5 s (100 camera frames),
// then the localisation corrected the pose by 0.2 m, and the newest frames,
// from the grasp's approach, put it there. The plain mean of all stays
// within 6 cm of the old place; the estimate follows the newest frames.
TEST(TrolleyRegistry, TheEstimateFollowsTheNewestSightingsAfterTheMapFrameMoved) {
  for (const int memory : {0, 20}) {
    ManipulationOptions o;
    o.min_sightings = 1;
    o.sighting_memory = memory;
    TrolleyRegistry reg(o);
    double t = 0.0;
    for (int i = 0; i < 100; ++i, t += 0.05) reg.observe({{12.0 + (i % 2 ? 0.03 : -0.03), 27.0, 0.0}}, t, {});
    for (int i = 0; i < 40; ++i, t += 0.05) reg.observe({{12.2, 27.0, 0.0}}, t, {});
    ASSERT_EQ(reg.trolleys().size(), 1u);
    const double x = reg.trolleys()[0].pose.x;
    if (memory == 0) {
      EXPECT_NEAR(x, 12.0 + 0.2 * 40 / 140, 1e-9) << "the mean of all";
    } else {
      // (20/21)^40: 14 % of the old place left.
      EXPECT_NEAR(x, 12.2, 0.03);
      EXPECT_GT(x, 12.17);
    }
    // Frame-to-frame noise averages out either way: 0.03 m each, alternating.
    for (int i = 0; i < 40; ++i, t += 0.05) reg.observe({{12.2 + (i % 2 ? 0.03 : -0.03), 27.0, 0.0}}, t, {});
    if (memory > 0) EXPECT_NEAR(reg.trolleys()[0].pose.x, 12.2, 0.01);
  }
}

TEST(TrolleyRegistry, ADetectionOfNothingKnownIsTentativeUntilSeenFrameAfterFrame) {
  TrolleyRegistry reg;  // min_sightings 3, each within 0.25 s of the one before
  world_model::TrackedProposal p;
  p.id = 4;
  p.centroid = {3.0, 2.0};
  // A detector's false positive: one frame here, one there.
  reg.observe({{8.0, 1.0, 0.0}}, 0.0, {p});
  reg.observe({{1.0, 5.0, 0.0}}, 0.05, {p});
  EXPECT_TRUE(reg.trolleys().empty());
  // Two frames, then a gap longer than the window: still nothing.
  reg.observe({{3.0, 2.0, 0.1}}, 1.0, {p});
  reg.observe({{3.02, 2.0, 0.1}}, 1.05, {p});
  auto o = reg.observe({{3.01, 2.0, 0.1}}, 2.5, {p});
  EXPECT_TRUE(reg.trolleys().empty());
  EXPECT_TRUE(o.in_view.empty());
  // Three frames in a row: known, its pose the mean of all three, the
  // proposal under it confirmed, in view.
  reg.observe({{3.0, 2.0, 0.1}}, 2.55, {p});
  o = reg.observe({{3.04, 2.0, 0.1}}, 2.6, {p});
  ASSERT_EQ(reg.trolleys().size(), 1u);
  EXPECT_NEAR(reg.trolleys()[0].pose.x, (3.01 + 3.0 + 3.04) / 3.0, 1e-9);
  EXPECT_EQ(reg.trolleys()[0].sightings, 3);
  EXPECT_EQ(reg.trolleys()[0].proposal, 4);
  ASSERT_EQ(o.confirmed.size(), 1u);
  ASSERT_EQ(o.created.size(), 1u);
  EXPECT_EQ(o.in_view.size(), 1u);
  // Known now: one more frame is one more sighting, no new trolley.
  o = reg.observe({{3.0, 2.0, 0.1}}, 2.65, {p});
  EXPECT_EQ(reg.trolleys().size(), 1u);
  EXPECT_EQ(reg.trolleys()[0].sightings, 4);
  EXPECT_TRUE(o.created.empty());
}

TEST(TargetSelector, GraspPosePutsTheGripperOnTheHandle) {
  MissionFixture f(oneRoom());
  const Pose2 trolley{5.0, 3.0, 0.7};
  const Pose2 g = f.ctx.selector.graspPose(trolley);
  const Vec2 gripper = g.transform({f.robot.gripper.offset, 0.0});
  const Vec2 handle = trolley.transform({-f.robot.gripper.handle_to_centre, 0.0});
  EXPECT_NEAR((gripper - handle).norm(), 0.0, 1e-9);
  EXPECT_NEAR(g.yaw, trolley.yaw, 1e-12);
  const Pose2 pre = f.ctx.selector.preGraspPose(trolley);
  EXPECT_NEAR((pre.position() - g.position()).norm(), f.skills.manipulation.pre_grasp_distance, 1e-9);
}

TEST(TargetSelector, ProposalsComeBeforeFrontiers) {
  // A trolley behind the robot: the LiDAR proposes it, the camera cannot judge it.
  MissionFixture f(oneRoom({{0.9 + 0.1, 1.2, M_PI / 2}}, 12.0, 6.0));
  f.look(0.5);
  ASSERT_FALSE(f.ctx.mapper.map().frontiers.empty());
  int pending = 0;
  for (const auto& p : f.ctx.mapper.map().proposals) pending += p.state == world_model::ProposalState::kNew;
  ASSERT_GE(pending, 1);
  const Target t = f.select();
  EXPECT_EQ(t.kind, TargetKind::kProposal);
  EXPECT_EQ(t.group, 1);
  EXPECT_GE(f.ctx.selector.lastStats().groups[1], 1);
  // Its viewpoint keeps the footprint clear and faces the proposal from the camera.
  EXPECT_GE(f.ctx.navigator.clearance(f.ctx.mapper.map(), t.goal, false), f.skills.planning.clearance_margin);
  // ... and sees it: nothing of the map between the camera and the proposal.
  const Vec2 camera = t.goal.transform({f.robot.gripper.offset, 0.0});
  EXPECT_TRUE(lineOfSight(f.ctx.mapper.map().band, camera, camera + 0.7 * (t.point - camera)));
}

// A frontier given up beside a trolley (its shadow, reached and still open)
// does not hide the trolley's proposal; a proposal the robot failed to reach
// twice (the proposals' own list) is skipped.
TEST(TargetSelector, AFrontierGivenUpBesideAProposalDoesNotHideIt) {
  MissionFixture f(oneRoom({{0.9 + 0.1, 1.2, M_PI / 2}}, 12.0, 6.0));
  f.look(0.5);
  const world_model::TrackedProposal* pending = nullptr;
  for (const auto& p : f.ctx.mapper.map().proposals)
    if (p.state == world_model::ProposalState::kNew) pending = &p;
  ASSERT_NE(pending, nullptr);
  f.ctx.memory.giveUpFrontier(pending->centroid + Vec2(0.3, 0.0), false);
  Target t = f.select();
  EXPECT_EQ(t.kind, TargetKind::kProposal);
  EXPECT_EQ(t.id, pending->id);
  f.ctx.memory.giveUpProposal(pending->centroid + Vec2(0.3, 0.0));
  t = f.select();
  EXPECT_TRUE(t.kind != TargetKind::kProposal || t.id != pending->id);
  EXPECT_GE(f.ctx.selector.lastStats().dropped_blacklisted, 1);
}

TEST(TargetSelector, ATrolleyInViewIsTheGoalAtOnce) {
  MissionFixture f(oneRoom({{5.5, 3.0, 0.0}}, 12.0, 6.0));
  f.look(0.5);
  std::vector<Pose2> seen;
  for (const auto& d : f.sim.detections()) seen.push_back(d.pose);
  ASSERT_EQ(seen.size(), 1u);
  f.ctx.trolleys_in_view = f.see(seen);
  const Target t = f.select();
  EXPECT_EQ(t.kind, TargetKind::kTrolley);
  EXPECT_EQ(t.group, 0) << "chosen without the TSP";
  EXPECT_NEAR((t.goal.position() - f.ctx.selector.preGraspPose(f.ctx.trolleys.trolleys()[0].pose).position()).norm(),
              0.0, 1e-9);
}

TEST(TargetSelector, NothingLeftInAFullySeenEmptyRoom) {
  MissionFixture f(oneRoom({}, 5.0, 4.0));
  f.look(0.5);
  EXPECT_TRUE(f.ctx.mapper.map().frontiers.empty());
  EXPECT_EQ(f.select().kind, TargetKind::kNone);
}

TEST(Navigator, AGoalInsideTheMarginIsPlannedOnlyWhenChosenSo) {
  // A pose beside the room's wall, 5-9 cm clear of it (inside the 0.1 m
  // margin): a goal like any other is blocked; one the caller chose that
  // near on purpose (the approach's pre-grasp pose) is planned at half the
  // margin.
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.5);
  std::optional<Pose2> tight;
  for (double y = 0.3; y < 1.0 && !tight; y += 0.005) {
    const Pose2 p{6.0, y, 0.0};
    const double c = f.ctx.navigator.clearance(f.ctx.mapper.map(), p, false);
    if (c > 0.06 && c < 0.09) tight = p;
  }
  ASSERT_TRUE(tight.has_value());
  NavigationGoal g;
  g.pose = *tight;
  EXPECT_FALSE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), g, f.sim.clock().now()));
  EXPECT_EQ(f.ctx.navigator.lastPlanStatus(), PlanResult::Status::kGoalBlocked);
  g.tight_goal = true;
  EXPECT_TRUE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), g, f.sim.clock().now()))
      << f.ctx.navigator.reason();
}

TEST(Navigator, AStartInsideTheMarginIsLeftWithoutGivingUpTheMarginElsewhere) {
  // The robot starts 4-6 cm from the room's south wall (inside the 0.1 m
  // margin: after an approach, holding a trolley taken from beside a table);
  // a pillar stands between it and the goal. The plan may stay that near
  // the wall while it leaves (escape_radius), and keeps the full margin
  // beyond: planned with no margin all the way (before), it passed the
  // pillar, or a door, at a millimetre, into the safety check.
  hw::sim::World w = oneRoom({}, 12.0, 6.0);
  w.solids.push_back(hw::sim::Prism::cylinder({6.0, 1.0}, 0.3, 0.0, 3.0, hw::sim::PointClass::kPillar));
  MissionFixture f(std::move(w));
  f.look(0.5);
  const world_model::HybridMap& map = f.ctx.mapper.map();
  std::optional<Pose2> tight;
  for (double y = 0.3; y < 1.0 && !tight; y += 0.005) {
    const Pose2 p{3.0, y, 0.0};
    const double c = f.ctx.navigator.clearance(map, p, false);
    if (c > 0.04 && c < 0.06) tight = p;
  }
  ASSERT_TRUE(tight.has_value());
  NavigationGoal g;
  g.pose = {9.0, 0.8, 0.0};
  ASSERT_TRUE(f.ctx.navigator.start(map, *tight, g, f.sim.clock().now())) << f.ctx.navigator.reason();
  const std::vector<PathPose>& path = f.ctx.navigator.path();
  ASSERT_GT(path.size(), 10u);
  double far_worst = 1e9;
  for (const PathPose& p : path)
    if ((p.pose.position() - tight->position()).norm() > 2.0 + 1e-6)
      far_worst = std::min(far_worst, f.ctx.navigator.clearance(map, p.pose, false));
  EXPECT_GE(far_worst, 0.1 - 1e-6) << "the margin was given up beyond the start";
}

TEST(Navigator, DrivesToAFreePoseOnTheMap) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.5);
  const Pose2 goal{6.0, 2.0, -M_PI / 2};
  ASSERT_GE(f.ctx.navigator.clearance(f.ctx.mapper.map(), goal, false), 0.1);
  NavigationGoal g;
  g.pose = goal;
  ASSERT_TRUE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), g, f.sim.clock().now()))
      << f.ctx.navigator.reason();
  Navigator::Status s = Navigator::Status::kFollowing;
  for (int i = 0; i < 20 * 60 && s == Navigator::Status::kFollowing; ++i) {
    while (std::optional<Scan> scan = f.sim.pollScan()) f.ctx.mapper.update(*scan);
    ControlCommand cmd;
    s = f.ctx.navigator.step(f.ctx.mapper.map(), {f.sim.pose(), f.sim.speed(), f.sim.steeringAngle()},
                             f.sim.clock().now(), &cmd);
    f.sim.command({cmd.speed, cmd.steer});
    f.sim.step();
  }
  EXPECT_EQ(s, Navigator::Status::kReached) << f.ctx.navigator.reason();
  EXPECT_LT((f.sim.pose().position() - goal.position()).norm(), 0.25);
  EXPECT_TRUE(f.sim.collisions().empty());
}

// A navigation to the second of two candidates (the first is in the wall)
// that re-plans on the way (the robot held still: no progress) still
// reports the second as the one it reached: ReturnToDock and the viewpoint
// and look-around nodes tell by it which goal they stand at. (The re-plan's
// own request has one candidate; its index 0 once replaced the
// navigation's, and a robot that reached the pose near a blocked dock
// counted as at the dock.)
TEST(Navigator, AReplanKeepsTheCandidateTheNavigationChose) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.5);
  const Pose2 goal{6.0, 2.0, -M_PI / 2};
  GoalCandidate in_wall, free;
  in_wall.goal.pose = {0.02, 3.0, M_PI};
  free.goal.pose = goal;
  ASSERT_TRUE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), {in_wall, free}, f.sim.clock().now()))
      << f.ctx.navigator.reason();
  Navigator::Status s = f.ctx.navigator.status();
  for (int i = 0; i < 20 * 90 && (s == Navigator::Status::kFollowing || s == Navigator::Status::kPlanning); ++i) {
    while (std::optional<Scan> scan = f.sim.pollScan()) f.ctx.mapper.update(*scan);
    ControlCommand cmd;
    s = f.ctx.navigator.step(f.ctx.mapper.map(), {f.sim.pose(), f.sim.speed(), f.sim.steeringAngle()},
                             f.sim.clock().now(), &cmd);
    // Held still until the navigator has re-planned for want of progress.
    f.sim.command(f.ctx.navigator.replans() == 0 ? hw::Command{0.0, 0.0} : hw::Command{cmd.speed, cmd.steer});
    f.sim.step();
  }
  EXPECT_EQ(s, Navigator::Status::kReached) << f.ctx.navigator.reason();
  EXPECT_GE(f.ctx.navigator.replans(), 1);
  EXPECT_EQ(f.ctx.navigator.chosenCandidate(), 1);
  EXPECT_LT((f.sim.pose().position() - goal.position()).norm(), 0.25);
}

// skills.navigation.request_budget: one request's searches stop once they
// have spent its budget; the pose candidates left are skipped and say why,
// a free pose near a point is still looked for. Office seed 19 (stop 55):
// pre-grasp candidates that each ran out of expansions planned for 95 s
// of simulated time while the robot stood.
TEST(Navigator, ARequestsSearchesStopWhenTheyHaveSpentItsBudget) {
  auto attemptsWith = [](double budget) {
    skills::SkillsOptions o;
    o.planning.max_expansions = 5;      // too few to find the way round the wall
    o.planning.unknown_blocks = false;  // the goals behind the wall are not blocked for being unseen
    o.navigation.request_budget = budget;
    hw::sim::World w = oneRoom({}, 12.0, 6.0, Pose2{2.0, 3.0, 0.0});
    w.solids.push_back(hw::sim::Prism::wall({6.0, 0.0}, {6.0, 4.5}, 0.2));  // a way round it at y > 4.6
    MissionFixture f(w, o);
    f.look(1.0);
    std::vector<GoalCandidate> g;
    for (double y : {1.0, 1.5, 2.0, 2.5, 3.0}) {
      GoalCandidate c;
      c.goal.pose = {9.0, y, M_PI};  // facing back: a turn the robot has to search for
      g.push_back(c);
    }
    GoalCandidate near;
    near.kind = GoalCandidate::Kind::kFreePoseNear;
    near.point = {9.0, 2.0};
    near.r_min = 0.0;
    near.r_max = 1.0;
    g.push_back(near);
    EXPECT_FALSE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), g, f.sim.clock().now()))
        << f.ctx.navigator.chosenCandidate();
    return f.ctx.navigator.attempts();
  };
  const std::vector<PlanAttempt> capped = attemptsWith(2.0), all = attemptsWith(0.0);
  ASSERT_EQ(capped.size(), 6u);
  ASSERT_EQ(all.size(), 6u);
  int skipped = 0;
  for (const PlanAttempt& a : capped)
    if (a.skipped && a.reason.find("the request's search budget is spent") != std::string::npos) ++skipped;
  EXPECT_GE(skipped, 3) << "the first search or two spend 2 x 5 expansions";
  EXPECT_FALSE(capped.back().skipped) << "the free pose near the point is still tried";
  for (const PlanAttempt& a : all) EXPECT_FALSE(a.skipped) << a.reason;
  EXPECT_EQ(all.front().status, PlanResult::Status::kBudgetExhausted);
}

// skills.navigation.block_horizon: a block far along the path (someone
// crossing a corridor ahead) is checked again next period, not re-planned
// for; the same block re-plans once the robot comes within the horizon.
// Without a horizon (0) it re-plans at the first check.
TEST(Navigator, ABlockBeyondTheHorizonWaitsUntilTheRobotComesNear) {
  auto firstReplanAt = [](double horizon, double* robot_x) {
    skills::SkillsOptions o;
    o.navigation.block_horizon = horizon;
    MissionFixture f(oneRoom({}, 12.0, 6.0, Pose2{2.0, 3.0, 0.0}), o);
    f.look(1.0);
    GoalCandidate c;
    c.goal.pose = {10.0, 3.0, 0.0};
    EXPECT_TRUE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), {c}, f.sim.clock().now()))
        << f.ctx.navigator.reason() << " "
        << (f.ctx.navigator.attempts().empty() ? "" : f.ctx.navigator.attempts()[0].reason);
    for (int i = 0; i < 20 * 60; ++i) {
      while (std::optional<Scan> scan = f.sim.pollScan()) f.ctx.mapper.update(*scan);
      // A block across the path at x = 7.5 that only this
      // map copy holds (the LiDAR never clears it).
      world_model::HybridMap m = f.ctx.mapper.map();
      for (int y = 0; y < m.band.height; ++y)
        for (int x = 0; x < m.band.width; ++x) {
          const Vec2 at = m.band.center(x, y);
          if (std::abs(at.x() - 7.5) < 0.15 && std::abs(at.y() - 3.0) < 0.8)
            m.band.cells[static_cast<size_t>(y) * m.band.width + x] = Cell::kOccupied;
        }
      m.version += 100000;
      ControlCommand cmd;
      f.ctx.navigator.step(m, {f.sim.pose(), f.sim.speed(), f.sim.steeringAngle()}, f.sim.clock().now(), &cmd);
      if (f.ctx.navigator.replans() > 0) {
        *robot_x = f.sim.pose().x;
        return f.sim.clock().now();
      }
      f.sim.command({cmd.speed, cmd.steer});
      f.sim.step();
    }
    return -1.0;
  };
  double x_whole = 0.0, x_near = 0.0;
  const double t_whole = firstReplanAt(0.0, &x_whole), t_near = firstReplanAt(2.0, &x_near);
  ASSERT_GT(t_whole, 0.0) << "the block re-plans at once without a horizon";
  ASSERT_GT(t_near, 0.0) << "and within the horizon with one";
  EXPECT_LT(x_whole, 3.0) << "at the first check, 4.5 m short of it";
  EXPECT_GT(t_near, t_whole + 1.0);
  EXPECT_GT(x_near, 3.5) << "not before the block came within about 2 m of the footprint's path";
}

// A room seen only through its door: the frontier inside it has a goal
// pose in the little that is known of the room; its viewpoint is a pose in
// open space that sees the frontier over known free floor, through the door.
TEST(Navigator, AViewpointSeesAFrontierBehindADoor) {
  MissionFixture f(twoRooms(12.0, 6.0, 1.2, Pose2{3.0, 3.0, 0.0}));
  f.look(0.3);
  const world_model::HybridMap& map = f.ctx.mapper.map();
  const world_model::Frontier* behind = testsupport::frontierBeyond(map, 6.6);
  ASSERT_NE(behind, nullptr) << map.frontiers.size() << " frontiers, none in the east room";
  const Vec2 robot = f.sim.pose().position();
  const std::optional<Pose2> v = f.ctx.navigator.viewpointNear(map, behind->target, robot, 1.0, 3.0, false);
  ASSERT_TRUE(v.has_value());
  // The pose is the rear axle's; the footprint's middle is in [1, 3] m.
  const double d = (v->position() - behind->target).norm();
  EXPECT_GE(d, 1.0 - 0.5);
  EXPECT_LE(d, 3.0 + 0.5);
  EXPECT_GE(f.ctx.navigator.clearance(map, *v, false), 0.1);
  EXPECT_TRUE(lineOfSight(map.band, v->position(), behind->target));
  // It faces the frontier.
  const double bearing = std::atan2(behind->target.y() - v->y, behind->target.x() - v->x);
  EXPECT_LT(std::abs(std::remainder(bearing - v->yaw, 2 * M_PI)), 0.05);
  // More open than the nearest free pose, the frontier's own goal pose.
  const std::optional<Pose2> near = f.ctx.navigator.freePoseNear(map, behind->target, 0.6, 2.0, false);
  ASSERT_TRUE(near.has_value());
  EXPECT_GE(std::min(f.ctx.navigator.clearance(map, *v, false), 0.6),
            std::min(f.ctx.navigator.clearance(map, *near, false), 0.6) - 1e-9);
  // A target deep in unknown space has no viewpoint.
  EXPECT_FALSE(f.ctx.navigator.viewpointNear(map, {10.5, 0.8}, robot, 1.0, 3.0, false).has_value());
}

TEST(Navigator, NoPathIntoUnknownSpace) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(0.2);
  NavigationGoal g;
  g.pose = {30.0, 3.0, 0.0};  // outside the building: never seen
  EXPECT_FALSE(f.ctx.navigator.start(f.ctx.mapper.map(), f.sim.pose(), g, 0.0));
  EXPECT_EQ(f.ctx.navigator.status(), Navigator::Status::kFailed);
  EXPECT_NE(f.ctx.navigator.reason().find("no path"), std::string::npos) << f.ctx.navigator.reason();
}

}  // namespace
}  // namespace trolleybot::skills
