// The mission loop's stages with the worker model (issue #31): a search
// never holds up a command, a result comes in at its due period, a result
// planned on an older map that the newer one blocks is planned again, a
// cancelled navigation stays cancelled, the control loop's own checks give
// the whole distance field's answers, the safety guard stops what it must,
// and a mission is the same with 0, 1 or 2 worker threads.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "tests/support/mission_fixture.h"

namespace trolleybot {
namespace {

using skills::Navigator;
using skills::PathPose;
using testsupport::MissionFixture;
using testsupport::oneRoom;

const std::string kTrees = std::string(TROLLEYBOT_SOURCE_DIR) + "/trees";

skills::NavigationGoal goalAt(const Pose2& p) {
  skills::NavigationGoal g;
  g.pose = p;
  return g;
}

/// Marks the band cells in [lo, hi] occupied and counts it as a new map.
void block(world_model::HybridMap* map, const Vec2& lo, const Vec2& hi) {
  OccupancyGrid2D& g = map->band;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const Vec2 c = g.center(x, y);
      if (c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y())
        g.cells[static_cast<size_t>(y) * g.width + x] = Cell::kOccupied;
    }
  ++map->version;
}

/// A job that holds the only worker until `go` (a planner slower than any period).
Workers::Ticket<int> holdTheWorker(Workers* w, std::atomic<bool>* go) {
  return w->submit<int>(1.0, [go](WorkMeter& m) {
    while (!*go && !m.cancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return 0;
  });
}

/// A navigator on the wall clock whose one worker is held (until `go`) by
/// a job queued before its first search: a planner slower than any period.
struct HeldNavigation {
  HeldNavigation() : f(oneRoom({}, 12.0, 6.0)), w(1, WorkTiming::kWallClock), nav(f.robot, f.skills) {
    f.look(1.0);
    blocker = holdTheWorker(&w, &go);
    nav.setWorkers(&w);
    state = {f.sim.pose(), 0.0, 0.0};
  }
  ~HeldNavigation() { go = true; }  // a failed assertion must not leave the navigator waiting on its worker
  MissionFixture f;
  Workers w;
  std::atomic<bool> go{false};
  Workers::Ticket<int> blocker;
  Navigator nav;
  skills::VehicleState state;
};

TEST(MissionLoop, APlannerSlowerThanAPeriodNeverDelaysACommand) {
  HeldNavigation h;
  const world_model::HybridMap& map = h.f.ctx.mapper.map();
  Navigator& nav = h.nav;
  const skills::VehicleState& state = h.state;
  Workers& w = h.w;
  std::atomic<bool>& go = h.go;
  ASSERT_TRUE(nav.start(map, state.pose, goalAt({8.0, 3.0, 0.0}), 0.0));
  // Forty periods while the search cannot even start: each step returns at
  // once (had it waited, this test would never end) with a stop.
  for (int k = 0; k < 40; ++k) {
    w.setPeriod(k);
    skills::ControlCommand cmd{1.0, 0.3};
    EXPECT_EQ(nav.step(map, state, 0.05 * k, &cmd), Navigator::Status::kPlanning);
    EXPECT_EQ(cmd.speed, 0.0);
  }
  go = true;
  skills::ControlCommand cmd;
  Navigator::Status s = Navigator::Status::kPlanning;
  for (int k = 40; k < 40000 && s == Navigator::Status::kPlanning; ++k) {
    w.setPeriod(k);
    s = nav.step(map, state, 0.05 * k, &cmd);
    if (s == Navigator::Status::kPlanning) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(s, Navigator::Status::kFollowing) << nav.reason();
  EXPECT_GT(cmd.speed, 0.0);  // the first command of the path
}

TEST(MissionLoop, APlanComesInAtItsDuePeriod) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(1.0);
  const world_model::HybridMap& map = f.ctx.mapper.map();
  for (int threads : {0, 2}) {
    Workers w(threads, WorkTiming::kSimulated);
    Navigator nav(f.robot, f.skills);
    nav.setWorkers(&w);
    const skills::VehicleState state{f.sim.pose(), 0.0, 0.0};
    w.setPeriod(0);
    ASSERT_TRUE(nav.start(map, state.pose, goalAt({9.0, 4.0, 0.5}), 0.0));
    long first = -1;
    for (long k = 0; k < 5000 && first < 0; ++k) {
      w.setPeriod(k);
      skills::ControlCommand cmd;
      if (nav.step(map, state, 0.05 * k, &cmd) != Navigator::Status::kPlanning) first = k;
    }
    ASSERT_EQ(nav.status(), Navigator::Status::kFollowing) << nav.reason();
    ASSERT_EQ(nav.planningWork().size(), 1u);
    const double work = static_cast<double>(nav.planningWork()[0]);
    EXPECT_GT(work, 0.0);
    const long due = std::max(1L, static_cast<long>(std::ceil(work / f.skills.workers.planning_per_period - 1e-9)));
    EXPECT_EQ(first, due) << threads << " threads, " << work << " units";
  }
}

TEST(MissionLoop, APlanTheNewerMapBlocksIsPlannedAgain) {
  MissionFixture f(oneRoom({}, 12.0, 6.0));
  f.look(1.0);
  world_model::HybridMap map = f.ctx.mapper.map();
  Workers w(1, WorkTiming::kSimulated);
  Navigator nav(f.robot, f.skills);
  nav.setWorkers(&w);
  const skills::VehicleState state{f.sim.pose(), 0.0, 0.0};
  w.setPeriod(0);
  ASSERT_TRUE(nav.start(map, state.pose, goalAt({8.0, 3.0, 0.0}), 0.0));
  // Before it is due, the map fills in across the straight way (a person
  // stepped in): the path planned on the old map is blocked on this one.
  block(&map, {4.5, 1.6}, {4.8, 4.4});
  for (long k = 0; k < 5000 && nav.status() == Navigator::Status::kPlanning; ++k) {
    w.setPeriod(k);
    skills::ControlCommand cmd;
    nav.step(map, state, 0.05 * k, &cmd);
  }
  EXPECT_EQ(nav.staleResults(), 1) << nav.reason();
  ASSERT_EQ(nav.status(), Navigator::Status::kFollowing) << nav.reason();
  EXPECT_EQ(nav.planningWork().size(), 2u);  // the first plan, then the one on the new map
  EXPECT_FALSE(nav.freeSpace().pathBlocked(map, nav.path(), state.pose, false));
  // It goes around: beyond the block's ends.
  bool around = false;
  for (const PathPose& p : nav.path())
    around = around || (std::abs(p.pose.x - 4.65) < 0.3 && (p.pose.y < 1.6 || p.pose.y > 4.4));
  EXPECT_TRUE(around);
}

TEST(MissionLoop, ACancelledNavigationStaysCancelled) {
  HeldNavigation h;
  const world_model::HybridMap& map = h.f.ctx.mapper.map();
  Navigator& nav = h.nav;
  const skills::VehicleState& state = h.state;
  Workers& w = h.w;
  std::atomic<bool>& go = h.go;
  ASSERT_TRUE(nav.start(map, state.pose, goalAt({8.0, 3.0, 0.0}), 0.0));
  nav.cancel();  // the node that asked was halted
  go = true;
  for (int k = 0; k < 200; ++k) {
    w.setPeriod(k);
    skills::ControlCommand cmd;
    EXPECT_EQ(nav.step(map, state, 0.05 * k, &cmd), Navigator::Status::kIdle);
    EXPECT_EQ(cmd.speed, 0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(nav.path().empty());
  EXPECT_TRUE(nav.planningWork().empty());  // its result was never taken in
}

TEST(MissionLoop, TheLoopsOwnChecksGiveTheDistanceFieldsAnswers) {
  // FreeSpace::bodyClearance and pathBlocked search around the footprint
  // instead of building a distance field; up to their reach they are the
  // field's numbers, to the bit.
  MissionFixture f(oneRoom({{6.0, 2.0, 0.4}}, 9.0, 6.0));
  f.look(1.0);
  const world_model::HybridMap& map = f.ctx.mapper.map();
  const skills::FreeSpace& space = f.ctx.navigator.freeSpace();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0.3, 8.7), uy(0.3, 5.7), uyaw(-M_PI, M_PI);
  int compared = 0, blocked_paths = 0;
  for (bool holding : {false, true}) {
    const skills::HybridAStar field(map.band, skills::vehicleGeometryOf(f.robot, holding), f.skills.planning);
    for (int i = 0; i < 300; ++i) {
      const Pose2 p{ux(rng), uy(rng), uyaw(rng)};
      const double want = field.bodyClearance(p);
      if (want < skills::kLocalReach - 0.05) {
        EXPECT_DOUBLE_EQ(space.bodyClearance(map, p, holding), want) << p.x << ", " << p.y;
        ++compared;
      } else {
        EXPECT_GE(space.bodyClearance(map, p, holding), skills::kLocalReach - 0.1);
      }
      // A straight path from p: blocked exactly when a footprint on it touches.
      std::vector<PathPose> path;
      for (int j = 0; j < 30; ++j)
        path.push_back({{p.x + 0.1 * j * std::cos(p.yaw), p.y + 0.1 * j * std::sin(p.yaw), p.yaw}, false});
      bool touches = false;
      for (size_t j = 3; j < path.size(); j += 2) touches = touches || field.footprintClearance(path[j].pose) < 0.0;
      EXPECT_EQ(space.pathBlocked(map, path, p, holding).has_value(), touches) << p.x << ", " << p.y;
      blocked_paths += touches;
    }
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(blocked_paths, 20);
}

/// Steps the robot standing still until its first scan (at most 20 periods)
/// and sets the period's clock and state from the simulator.
std::optional<Scan> firstScanStanding(MissionFixture& f) {
  std::optional<Scan> scan;
  for (int i = 0; i < 20 && !scan; ++i) {
    f.sim.command({0.0, 0.0});
    f.sim.step();
    scan = f.sim.pollScan();
  }
  f.ctx.now = f.sim.clock().now();
  f.ctx.state = {f.sim.pose(), 0.0, 0.0};
  return scan;
}

TEST(MissionLoop, TheSafetyGuardStopsACommandTowardsAReturnOnly) {
  // The robot 0.45 m from the east wall, facing it.
  const RobotModel model;
  MissionFixture f(oneRoom({}, 9.0, 6.0, Pose2{9.0 - 0.1 - model.base.front_overhang - 0.45, 3.0, 0.0}));
  const std::optional<Scan> scan = firstScanStanding(f);
  ASSERT_TRUE(scan.has_value());
  nodes::SafetyGuard guard(f.ctx);
  // No scan yet: nothing to stop for.
  EXPECT_EQ(guard.filter({1.0, 0.0}, 0.05).speed, 1.0);
  guard.takeScan(*scan);
  EXPECT_FALSE(guard.points().empty());
  EXPECT_EQ(guard.filter({0.3, 0.0}, 0.05).speed, 0.3);    // stops 0.45 m short: passes
  EXPECT_EQ(guard.filter({2.0, 0.0}, 0.05).speed, 0.0);    // would not stop in time
  EXPECT_EQ(guard.filter({-0.5, 0.0}, 0.05).speed, -0.5);  // away from it
  EXPECT_EQ(guard.stops(), 1);
  EXPECT_EQ(guard.episodes(), 1);
}

TEST(MissionLoop, TheSafetyGuardSeesAWallJustAheadOfAHeldLoad) {
  // The robot holds a trolley the grasp took 3 cm further out than the
  // nominal hold; the load's front stands 7 cm from the east wall's
  // returns (its face at x = 8.9, the returns' noise reaching 8.87). The
  // mapper's self mask (15 cm) hid that wall from the check: the load
  // touched a wall on office seed 1 that way.
  const RobotModel model;
  const double reach = model.gripper.offset + model.gripper.handle_to_centre + 0.03;  // axle to the load's centre
  const double front = reach + model.gripper.load_length - model.gripper.handle_to_centre;
  const Pose2 robot{8.9 - 0.10 - front, 3.0, 0.0};
  const Pose2 trolley{robot.x + reach, robot.y, 0.0};
  MissionFixture f(oneRoom({trolley}, 9.0, 6.0, robot));
  ASSERT_TRUE(f.sim.grasp().success);
  const std::optional<Scan> scan = firstScanStanding(f);
  ASSERT_TRUE(scan.has_value());
  f.ctx.takeHeld(0, trolley);  // the registry's estimate of it, exact here
  EXPECT_NEAR(f.ctx.held_load.x, reach, 1e-9);
  nodes::SafetyGuard guard(f.ctx);
  guard.takeScan(*scan);
  // The wall's returns beside the load are kept (the mapper's mask hid
  // them); the load's own are not.
  int wall = 0, load = 0;
  const Polygon2 outline = f.ctx.trolleyFootprint(f.ctx.heldLoadPose(), 0.0);
  for (const Vec2& p : guard.points()) {
    wall += p.x() > 8.85 && std::abs(p.y() - 3.0) < 0.3;
    load += pointInPolygon(outline, p);
  }
  EXPECT_GT(wall, 5);
  EXPECT_EQ(load, 0);
  EXPECT_EQ(guard.filter({0.3, 0.0}, 0.05).speed, 0.0);    // would bring the load within the margin
  EXPECT_EQ(guard.filter({-0.3, 0.0}, 0.05).speed, -0.3);  // away from it
  EXPECT_EQ(guard.filter({0.1, 0.0}, 0.05).speed, 0.1);    // stops 1.5 cm outside the margin
  // An estimate that puts the handle beyond the gripper's tolerances says
  // nothing of where the load is: the nominal hold then.
  f.ctx.takeHeld(0, {trolley.x + 0.5, trolley.y, 0.0});
  EXPECT_EQ(f.ctx.held_load.x, f.ctx.nominalHeldLoad().x);
  f.ctx.takeHeld(0, {trolley.x, trolley.y, 0.5});
  EXPECT_EQ(f.ctx.held_load.yaw, 0.0);
}

TEST(MissionLoop, TheHeldLoadIsFittedAcrossATurnAndAWallJustAheadStaysAWall) {
  // As above (the load's front 7 cm from the east wall's returns), with
  // skills.safety.fit_load on and the camera's estimate of the load 4 cm to
  // the left of where the gripper holds it. Standing, the fit waits: in one
  // scan the wall looks like the load's front rail. Backing out with the
  // wheels turned, the load stays put in the base frame and the wall does
  // not: the fit then puts the load back on its rails.
  const RobotModel model;
  const double reach = model.gripper.offset + model.gripper.handle_to_centre + 0.03;
  const double front = reach + model.gripper.load_length - model.gripper.handle_to_centre;
  const Pose2 robot{8.9 - 0.10 - front, 3.0, 0.0};
  const Pose2 trolley{robot.x + reach, robot.y, 0.0};
  skills::SkillsOptions o;
  o.safety.fit_load = true;
  MissionFixture f(oneRoom({trolley}, 9.0, 6.0, robot), o);
  ASSERT_TRUE(f.sim.grasp().success);
  const std::optional<Scan> scan = firstScanStanding(f);
  ASSERT_TRUE(scan.has_value());
  f.ctx.takeHeld(0, {trolley.x, trolley.y + 0.04, 0.0});
  ASSERT_NEAR(f.ctx.held_load.y, 0.04, 1e-9);
  nodes::SafetyGuard guard(f.ctx);
  guard.takeScan(*scan);
  EXPECT_FALSE(guard.loadFitted());
  int wall = 0;
  for (const Vec2& p : guard.points()) wall += p.x() > 8.85 && std::abs(p.y() - 3.0) < 0.3;
  EXPECT_GT(wall, 5);
  EXPECT_EQ(guard.filter({0.3, 0.0}, 0.05).speed, 0.0);
  // The load's own returns the mask misses, 4 cm off (within the load's true outline).
  auto ownReturnsKept = [&] {
    const Polygon2 truth = f.ctx.trolleyFootprint(f.sim.pose().compose({reach, 0.0, 0.0}), 0.0);
    int n = 0;
    for (const Vec2& p : guard.points()) n += pointInPolygon(truth, p);
    return n;
  };
  EXPECT_GT(ownReturnsKept(), 0);
  // Back out, wheels hard right, until the base has turned 15°.
  for (int i = 0; i < 400 && std::abs(wrapAngle(f.sim.pose().yaw)) < 15.0 * M_PI / 180; ++i) {
    f.sim.command({-0.3, -model.base.max_steer});
    f.sim.step();
    while (std::optional<Scan> s = f.sim.pollScan()) guard.takeScan(*s);
  }
  ASSERT_GE(std::abs(wrapAngle(f.sim.pose().yaw)), 15.0 * M_PI / 180);
  EXPECT_TRUE(guard.loadFitted());
  EXPECT_NE(f.ctx.events.back().what.find("the held load fitted to its returns"), std::string::npos);
  // Towards where the gripper holds it (on the axis, at the nominal reach),
  // as far as the mask's 3 cm of slack needs: the nearest pose that holds
  // every return of the load.
  EXPECT_LT(std::abs(f.ctx.held_load.y), 0.03);
  EXPECT_NEAR(f.ctx.held_load.x, reach, 0.03);
  for (int i = 0; i < 10; ++i) {  // standing: the scans' pose is the base's
    f.sim.command({0.0, 0.0});
    f.sim.step();
    while (std::optional<Scan> s = f.sim.pollScan()) guard.takeScan(*s);
  }
  EXPECT_EQ(ownReturnsKept(), 0);
}

TEST(MissionLoop, ASafetyCheckLooksAlongTheWholeArcToTheStop) {
  // A post that the footprint sweeps past on the way to the stop, clear of
  // the footprint at both ends of the arc: a check of the end pose alone
  // lets the command through.
  RobotBase base;
  skills::VehicleGeometry g = skills::vehicleGeometryOf(base);
  nodes::SafetyCheckInput in;
  in.pose = {0.0, 0.0, 0.0};
  in.period = 0.05;
  in.margin = 0.03;
  // At 1.5 m/s in a hard right turn the stop takes 0.64 m of arc; the post
  // stands 1 cm off the front left corner halfway along it, the corner that
  // swings out.
  std::vector<Vec2> post;
  const skills::ControlCommand cmd{1.5, -base.max_steer};
  const double kappa = std::tan(-base.max_steer) / base.wheelbase;
  const double reach = 1.5 * in.period + 1.5 * 1.5 / (2.0 * base.max_decel);
  const double s_mid = 0.5 * reach;
  const Pose2 mid{std::sin(kappa * s_mid) / kappa, (1.0 - std::cos(kappa * s_mid)) / kappa, kappa * s_mid};
  post.push_back(mid.transform({base.front_overhang + 0.01, base.width / 2 - 0.01}));
  in.points = &post;
  const Pose2 end{std::sin(kappa * reach) / kappa, (1.0 - std::cos(kappa * reach)) / kappa, kappa * reach};
  ASSERT_GT(nodes::footprintDistance(transformPolygon(end, g.footprint()), post, nullptr, 1.0), in.margin);
  ASSERT_GT(nodes::footprintDistance(transformPolygon(in.pose, g.footprint()), post, nullptr, 1.0), in.margin);
  EXPECT_TRUE(nodes::commandUnsafe(base, g, in, cmd));
  EXPECT_FALSE(nodes::commandUnsafe(base, g, in, {-0.5, 0.0}));  // backing away
}

TEST(MissionLoop, AMissionIsTheSameWithZeroOneOrTwoWorkerThreads) {
  struct Run {
    nodes::MissionResult result;
    std::string events;
    Pose2 end;
    int map_version = 0;
    size_t frontiers = 0;
  };
  auto once = [](int threads) {
    skills::SkillsOptions o;
    o.workers.threads = threads;
    MissionFixture f(oneRoom({{6.5, 4.0, 0.3}}), o, 7);
    Run r;
    r.result = f.runFile(kTrees + "/find_and_fetch.xml", 400.0);
    r.events = f.eventsText();
    r.end = f.sim.pose();
    r.map_version = f.ctx.mapper.map().version;
    r.frontiers = f.ctx.mapper.map().frontiers.size();
    EXPECT_EQ(f.sim.collectedCount(), 1) << r.events;
    return r;
  };
  const Run a = once(0), b = once(1), c = once(2);
  EXPECT_EQ(a.result.outcome, "complete") << a.events;
  EXPECT_GT(a.result.jobs, 100);  // scans, selections and plans went through the workers
  for (const Run* r : {&b, &c}) {
    EXPECT_EQ(r->result.outcome, a.result.outcome);
    EXPECT_EQ(r->result.sim_time, a.result.sim_time);
    EXPECT_EQ(r->result.distance, a.result.distance);
    EXPECT_EQ(r->result.scans, a.result.scans);
    EXPECT_EQ(r->result.ticks, a.result.ticks);
    EXPECT_EQ(r->result.jobs, a.result.jobs);
    EXPECT_EQ(r->result.safety_stops, a.result.safety_stops);
    EXPECT_EQ(r->events, a.events);
    EXPECT_EQ(r->end.x, a.end.x);
    EXPECT_EQ(r->end.y, a.end.y);
    EXPECT_EQ(r->end.yaw, a.end.yaw);
    EXPECT_EQ(r->map_version, a.map_version);
    EXPECT_EQ(r->frontiers, a.frontiers);
  }
}

TEST(MissionLoop, OnTheWallClockTheMissionStillCompletes) {
  // As on a robot (the ROS bridge): results are used whenever they arrive,
  // the loop never waits for a worker. Not reproducible, but the same
  // small mission ends the same way.
  MissionFixture f(oneRoom({{6.5, 4.0, 0.3}}), skills::SkillsOptions{}, 7);
  f.tree = std::make_unique<bt::Tree>(f.factory.createTreeFromFile(
      kTrees + "/find_and_fetch.xml", "", nodes::missionBlackboard(f.ctx.inputs), &f.sim.clock()));
  nodes::ExecutiveOptions o;
  o.max_sim_time = 400.0;
  o.progress_period = 0.0;
  o.timing = WorkTiming::kWallClock;
  nodes::Executive exec(f.ctx, *f.tree, o);
  const nodes::MissionResult r = exec.run();
  EXPECT_EQ(r.outcome, "complete") << f.eventsText();
  EXPECT_EQ(f.sim.collectedCount(), 1);
  EXPECT_EQ(r.times.wait_ms, 0.0);  // never waited for a worker
  EXPECT_TRUE(f.sim.collisions().empty());
}

TEST(MissionLoop, AHoldHaltsTheTreeStopsTheRobotAndTheMissionGoesOnAfter) {
  // The operator's pause (and an e-stop, a silent sensor: ExecutiveOptions::hold).
  MissionFixture f(oneRoom({{6.5, 4.0, 0.3}}), skills::SkillsOptions{}, 7);
  f.tree = std::make_unique<bt::Tree>(f.factory.createTreeFromFile(
      kTrees + "/find_and_fetch.xml", "", nodes::missionBlackboard(f.ctx.inputs), &f.sim.clock()));
  nodes::ExecutiveOptions o;
  o.max_sim_time = 600.0;
  o.progress_period = 0.0;
  double moving_at = -1.0;
  double max_speed_held = 0.0, held_from = -1.0;
  o.hold = [&]() -> std::string {
    const double t = f.sim.clock().now();
    if (moving_at < 0.0 && std::abs(f.sim.speed()) > 0.3) moving_at = t;
    // Held for 20 s from 2 s after it first drove fast, 1 s allowed to stop.
    if (moving_at >= 0.0 && t >= moving_at + 2.0 && t < moving_at + 22.0) {
      if (held_from < 0.0) held_from = t;
      if (t > held_from + 1.0) max_speed_held = std::max(max_speed_held, std::abs(f.sim.speed()));
      return "paused by the test";
    }
    return "";
  };
  nodes::Executive exec(f.ctx, *f.tree, o);
  const nodes::MissionResult r = exec.run();
  ASSERT_GT(moving_at, 0.0) << f.eventsText();
  EXPECT_EQ(max_speed_held, 0.0) << "moved while held";
  EXPECT_EQ(r.holds, 1);
  EXPECT_NEAR(r.held_s, 20.0, 0.1);
  EXPECT_EQ(r.outcome, "complete") << f.eventsText();
  EXPECT_EQ(f.sim.collectedCount(), 1);
  EXPECT_NE(f.eventsText().find("holding: paused by the test"), std::string::npos);
  EXPECT_NE(f.eventsText().find("resumed after holding 20 s"), std::string::npos) << f.eventsText();
  // The tree was halted: the running leaf was halted once by the hold.
  int halted = 0;
  for (const auto& [id, n] : r.node_counts) halted += n.halted;
  EXPECT_GE(halted, 1);
}

TEST(MissionLoop, ReturnHomeRunsTheHomeTreeInsteadAndEndsReturnedHome) {
  MissionFixture f(oneRoom({{6.5, 4.0, 0.3}}), skills::SkillsOptions{}, 7);
  f.tree = std::make_unique<bt::Tree>(f.factory.createTreeFromFile(
      kTrees + "/find_and_fetch.xml", "", nodes::missionBlackboard(f.ctx.inputs), &f.sim.clock()));
  bt::Tree home = f.factory.createTreeFromFile(kTrees + "/return_home.xml", "", nodes::missionBlackboard(f.ctx.inputs),
                                               &f.sim.clock());
  nodes::ExecutiveOptions o;
  o.max_sim_time = 600.0;
  o.progress_period = 0.0;
  o.home_tree = &home;
  o.return_home = [&] { return f.ctx.holding(); };  // as soon as it holds the trolley
  nodes::Executive exec(f.ctx, *f.tree, o);
  const nodes::MissionResult r = exec.run();
  EXPECT_EQ(r.outcome, "returned_home") << f.eventsText();
  EXPECT_EQ(f.sim.collectedCount(), 1) << "the home tree carries a held trolley to the dock";
  EXPECT_NE(f.eventsText().find("return home requested"), std::string::npos);
  EXPECT_LT((f.sim.pose().position() - f.sim.world().dock.pose.position()).norm(), 2.5);
}

}  // namespace
}  // namespace trolleybot
