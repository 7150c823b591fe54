// The path follower drives the simulated robot along Hybrid A* paths: through
// a door into the next room, and a turn that needs reversing; the command is
// applied by the test loop, as the executive will.

#include "skills/control/path_follower.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hw/sim/floor_grid.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"

namespace trolleybot::skills {
namespace {

const char* kTwoRooms = R"(name: two_rooms
ceiling: {height: 3.0}
walls:
  - {from: [0, 0], to: [12, 0]}
  - {from: [12, 0], to: [12, 6]}
  - {from: [12, 6], to: [0, 6]}
  - {from: [0, 6], to: [0, 0]}
  - {from: [6, 0], to: [6, 2.5]}
  - {from: [6, 3.5], to: [6, 6]}
obstacles:
  - {shape: box, center: [9, 4.5], size: [1.2, 0.8], height: 0.75}
dock: {pose: [1, 1, 0], radius: 0.8}
start: [2.0, 3.0, 0.0]
)";

struct FollowRun {
  FollowResult::Status status = FollowResult::Status::kFollowing;
  double worst_cross_track = 0.0, rms_cross_track = 0.0, seconds = 0.0;
  double fastest_in_door = 0.0;  ///< [m/s] with the rear axle within 0.8 m of x = 6 (the two rooms' door)
  Pose2 end;
  size_t collisions = 0;
  int updates = 0, command_changes = 0;  ///< while following; a change: the command differs from the last
};

/// The fast profile's control: 10 Hz, the NMPC at N = 10, dt = 0.2 s, solved every second period.
struct ControlSetup {
  double control_rate = 20.0;
  int horizon = 20;
  double dt = 0.1;
  int solve_every = 1;
};

/// Plans on the ground truth and follows at the simulator's control rate;
/// with `with_clearance` the follower gets the path's body clearances.
FollowRun follow(hw::sim::World world, const Pose2& goal, const Pose2* start = nullptr, bool with_clearance = false,
                 const ControlSetup& setup = {}) {
  if (start) world.start = *start;
  hw::sim::SimOptions so;
  so.control_rate = setup.control_rate;
  so.lidar.rows = 8;  // scans are not used here
  so.lidar.cols = 64;
  hw::sim::Simulator sim(world, so, 1);
  const VehicleGeometry v = skills::vehicleGeometryOf(so.robot.base);
  const HybridAStar planner(hw::sim::blockingGrid(world, so.robot.base, 0.05), v);
  const PlanResult plan = planner.plan(sim.pose(), goal);
  EXPECT_TRUE(plan.found()) << plan.reason;
  NmpcOptions tuning;
  tuning.horizon = setup.horizon;
  tuning.dt = setup.dt;
  PathFollowerOptions fo;
  fo.solve_every = setup.solve_every;
  PathFollower follower(v, skills::nmpcOptionsFor(so.robot.base, tuning), fo);
  ControlCommand last{};
  std::vector<double> clearance;
  if (with_clearance)
    for (const PathPose& p : plan.path) clearance.push_back(planner.bodyClearance(p.pose));
  follower.setPath(plan.path, clearance);
  FollowRun run{};
  run.status = FollowResult::Status::kFollowing;
  double sum_sq = 0.0;
  int n = 0;
  const double dt = 1.0 / so.control_rate;
  for (int i = 0; i < 120 * static_cast<int>(so.control_rate); ++i) {
    const FollowResult r = follower.update({sim.pose(), sim.speed(), sim.baseState().steer});
    run.status = r.status;
    if (r.status != FollowResult::Status::kFollowing) break;
    ++run.updates;
    run.command_changes += r.command.speed != last.speed || r.command.steer != last.steer;
    last = r.command;
    sim.command({r.command.speed, r.command.steer});
    sim.step();
    run.worst_cross_track = std::max(run.worst_cross_track, r.cross_track);
    if (std::abs(sim.pose().x - 6.0) < 0.8) run.fastest_in_door = std::max(run.fastest_in_door, std::abs(sim.speed()));
    sum_sq += r.cross_track * r.cross_track;
    ++n;
    run.seconds += dt;
  }
  run.rms_cross_track = n ? std::sqrt(sum_sq / n) : 0.0;
  run.end = sim.pose();
  run.collisions = sim.collisions().size();
  return run;
}

TEST(PathFollower, DrivesThroughADoorIntoTheNextRoom) {
  const hw::sim::World w = hw::sim::parseWorldYaml(kTwoRooms, "two_rooms.yaml");
  const Pose2 goal{9.5, 2.0, 0.0};
  const FollowRun run = follow(w, goal);
  EXPECT_EQ(run.status, FollowResult::Status::kReached) << toString(run.status);
  EXPECT_EQ(run.collisions, 0u);
  EXPECT_LT((run.end.position() - goal.position()).norm(), 0.2);
  EXPECT_LT(std::abs(std::remainder(run.end.yaw - goal.yaw, 2 * M_PI)), 0.1);
  // The cross-track error stays inside the planner's 0.10 m clearance margin.
  EXPECT_LT(run.worst_cross_track, 0.10);
  EXPECT_LT(run.rms_cross_track, 0.05);
}

// The fast profile's control (10 Hz, the NMPC at N = 10 with dt = 0.2 s
// solved every second period, its command held for its dt): through the
// door as well, with about half the solves.
TEST(PathFollower, DrivesThroughTheDoorSolvingEverySecondPeriod) {
  const hw::sim::World w = hw::sim::parseWorldYaml(kTwoRooms, "two_rooms.yaml");
  const Pose2 goal{9.5, 2.0, 0.0};
  const FollowRun every = follow(w, goal, nullptr, true, {10.0, 10, 0.2, 1});
  const FollowRun held = follow(w, goal, nullptr, true, {10.0, 10, 0.2, 2});
  for (const FollowRun* run : {&every, &held}) {
    EXPECT_EQ(run->status, FollowResult::Status::kReached) << toString(run->status);
    EXPECT_EQ(run->collisions, 0u);
    EXPECT_LT((run->end.position() - goal.position()).norm(), 0.2);
    EXPECT_LT(run->worst_cross_track, 0.10);
  }
  EXPECT_LE(held.command_changes, held.updates / 2 + 2) << "a command held for two periods";
  EXPECT_GT(every.command_changes, every.updates * 2 / 3) << "a new command every period";
}

// The 1 m door leaves the 0.6 m body 0.2 m a side: with the path's
// clearances the profile passes it at most at 0.3 + 1.2·0.2/0.5 = 0.78 m/s
// (a braking distance the safety check allows), and reaches the goal as
// before; without them the robot crosses the door faster.
TEST(PathFollower, SlowsDownInADoorWhenGivenThePathsClearance) {
  const hw::sim::World w = hw::sim::parseWorldYaml(kTwoRooms, "two_rooms.yaml");
  const Pose2 goal{9.5, 2.0, 0.0};
  const FollowRun plain = follow(w, goal);
  const FollowRun careful = follow(w, goal, nullptr, true);
  EXPECT_EQ(careful.status, FollowResult::Status::kReached) << toString(careful.status);
  EXPECT_EQ(careful.collisions, 0u);
  EXPECT_LT((careful.end.position() - goal.position()).norm(), 0.2);
  EXPECT_LT(careful.fastest_in_door, 0.8);
  EXPECT_GT(plain.fastest_in_door, careful.fastest_in_door + 0.1);
  EXPECT_LT(careful.worst_cross_track, 0.10);
}

TEST(PathFollower, FollowsAPathWithAChangeOfDirection) {
  const hw::sim::World w = hw::sim::parseWorldYaml(kTwoRooms, "two_rooms.yaml");
  // Turn around in the first room: ends facing back towards the west wall.
  const Pose2 goal{3.0, 3.0, M_PI};
  const FollowRun run = follow(w, goal);
  EXPECT_EQ(run.status, FollowResult::Status::kReached) << toString(run.status);
  EXPECT_EQ(run.collisions, 0u);
  EXPECT_LT((run.end.position() - goal.position()).norm(), 0.2);
  EXPECT_LT(run.worst_cross_track, 0.10);
}

// A turn on the spot between office furniture: several changes of
// direction, each started from rest (the profile's speed at a cusp is the
// previous segment's stop; the next must start anyway), the vehicle stopping
// a little short of some (it must still take them, and not skip a short one).
TEST(PathFollower, TurnsAroundWithSeveralChangesOfDirectionInTheOffice) {
  const hw::sim::World w = hw::sim::loadWorld("gen:office?seed=1&trolleys=0");
  for (const auto& [start, goal] : {std::pair<Pose2, Pose2>{{10.19, 13.60, 2.32}, {10.4, 13.4, -0.82}},
                                    std::pair<Pose2, Pose2>{{14.82, 4.34, -2.19}, {14.6, 4.6, 0.95}}}) {
    const FollowRun run = follow(w, goal, &start);
    EXPECT_EQ(run.status, FollowResult::Status::kReached) << toString(run.status) << " to " << goal.x << "," << goal.y;
    EXPECT_EQ(run.collisions, 0u);
    EXPECT_LT((run.end.position() - goal.position()).norm(), 0.2);
    EXPECT_LT(std::abs(std::remainder(run.end.yaw - goal.yaw, 2 * M_PI)), 0.1);
    EXPECT_LT(run.worst_cross_track, 0.10);
  }
}

}  // namespace
}  // namespace trolleybot::skills
