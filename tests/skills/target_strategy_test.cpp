// The frontier strategies of the exploration benchmark (docs/exploration.md)
// on one handmade hybrid map: the robot stands in room A with a frontier in
// its own room, a nearer one (by path) in the corridor through A's door, and
// a long one in room B, farther again. Each strategy must choose as its
// paper or code says.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "skills/planning/vehicle.h"
#include "skills/target_selector.h"
#include "tests/skills/grid_scenes.h"

namespace trolleybot::skills {
namespace {

// 30 m x 12 m: rooms A (x < 10) and B (x > 10) below y = 8, the corridor
// above; A's door at x 1–2.6, B's at x 12–13.6; A and B share a solid wall.
world_model::HybridMap handmadeMap(bool long_room_b_frontier, bool b_beside_the_wall = false) {
  world_model::HybridMap map;
  map.band = testing::scene(
      30.0, 12.0, 0.1,
      {{{0.0, 7.9}, {1.0, 8.1}}, {{2.6, 7.9}, {12.0, 8.1}}, {{13.6, 7.9}, {30.0, 8.1}}, {{9.9, 0.0}, {10.1, 8.0}}});
  // Unknown space behind each frontier (what FAEL's gain counts).
  auto unknown = [&](Vec2 lo, Vec2 hi) {
    for (int y = 0; y < map.band.height; ++y)
      for (int x = 0; x < map.band.width; ++x) {
        const Vec2 c = map.band.center(x, y);
        if (c.x() >= lo.x() && c.x() <= hi.x() && c.y() >= lo.y() && c.y() <= hi.y())
          map.band.cells[static_cast<size_t>(y) * map.band.width + x] = Cell::kUnknown;
      }
  };
  unknown({8.6, 0.2}, {9.8, 2.0});    // room A's corner
  unknown({2.0, 11.0}, {4.0, 12.0});  // the corridor's end
  unknown({12.0, 0.2}, {19.0, 1.4});  // along room B's far wall
  if (b_beside_the_wall) unknown({10.2, 4.6}, {10.9, 6.2});
  map.walls = map.band;
  map.room_label.assign(map.walls.cells.size(), 0);
  for (int y = 0; y < map.walls.height; ++y)
    for (int x = 0; x < map.walls.width; ++x) {
      const Vec2 c = map.walls.center(x, y);
      map.room_label[static_cast<size_t>(y) * map.walls.width + x] = c.y() > 8.0 ? 3 : (c.x() < 10.0 ? 1 : 2);
    }
  for (int id : {1, 2, 3}) {
    world_model::MapRoom r;
    r.id = id;
    r.corridor = id == 3;
    map.rooms.push_back(r);
  }
  auto frontier = [&](Vec2 a, Vec2 b, int room) {
    world_model::Frontier f;
    const int n = static_cast<int>(std::round((b - a).norm() / 0.1));
    for (int k = 0; k <= n; ++k) f.cells.push_back(a + (b - a) * (static_cast<double>(k) / std::max(1, n)));
    f.target = f.cells[f.cells.size() / 2];
    f.room = room;
    map.frontiers.push_back(f);
  };
  frontier({8.5, 0.6}, {8.5, 1.4}, 1);    // in the robot's room, ~8 m away
  frontier({3.0, 10.7}, {3.8, 10.7}, 3);  // the corridor, ~4.5 m by path through A's door
  if (long_room_b_frontier)
    frontier({12.5, 1.5}, {18.5, 1.5}, 2);  // room B: 6 m long, ~23 m by path
  else
    frontier({12.5, 1.5}, {13.3, 1.5}, 2);
  if (b_beside_the_wall) frontier({11.0, 5.0}, {11.0, 5.8}, 2);  // 1.8 m from A through the wall, ~22 m by path
  map.version = 1;
  return map;
}

/// A selector with `options` on `map`, frontiers only, the robot at `robot`.
struct Chooser {
  Chooser(const SkillsOptions& options, const world_model::HybridMap& map, const Pose2& robot)
      : selector(RobotModel{}, options), geometry(RobotModel{}, options.planning) {
    in.robot = robot;
    in.map = &map;
    in.proposals = in.trolleys_wanted = false;
  }
  Target select() { return selector.select(in, geometry); }
  TargetSelector selector;
  const FreeSpace geometry;
  SelectionInput in;
};

SkillsOptions withStrategy(const std::string& strategy) {
  SkillsOptions options;
  options.targets.strategy = strategy;
  return options;
}

Target choose(const std::string& strategy, const world_model::HybridMap& map, const Pose2& robot,
              SelectionStats* stats = nullptr) {
  Chooser c(withStrategy(strategy), map, robot);
  const Target t = c.select();
  if (stats) *stats = c.selector.lastStats();
  return t;
}

const Pose2 kRobot{2.0, 6.5, 0.0};  // in room A, 1.5 m from its door

/// One room (id 1, not a corridor) over all of `band`, with a 0.8 m frontier
/// across y at each of `xs`, centred on `y`.
world_model::HybridMap oneRoomMap(const OccupancyGrid2D& band, const std::vector<double>& xs, double y) {
  world_model::HybridMap map;
  map.band = band;
  map.walls = map.band;
  map.room_label.assign(map.walls.cells.size(), 1);
  world_model::MapRoom r;
  r.id = 1;
  map.rooms.push_back(r);
  for (double fx : xs) {
    world_model::Frontier f;
    for (double fy = y - 0.4; fy <= y + 0.4 + 1e-9; fy += 0.1) f.cells.push_back({fx, fy});
    f.target = {fx, y};
    f.room = 1;
    map.frontiers.push_back(f);
  }
  map.version = 1;
  return map;
}

TEST(TargetStrategy, TheMapIsAsDescribed) {
  const world_model::HybridMap map = handmadeMap(true);
  ASSERT_EQ(map.roomAt(kRobot.position()), 1);
  SelectionStats st;
  choose("frontier", map, kRobot, &st);
  // All three frontiers have goal poses and paths.
  std::string dropped;
  for (const Vec2& f : st.dropped_frontiers)
    dropped += " (" + std::to_string(f.x()) + ", " + std::to_string(f.y()) + ")";
  EXPECT_EQ(st.targets, 3) << st.dropped_no_goal << " without a goal, " << st.dropped_unreachable
                           << " unreachable:" << dropped;
}

TEST(TargetStrategy, FrontierTakesTheNearestByPathOutsideTheRoom) {
  const world_model::HybridMap map = handmadeMap(true);
  const Target t = choose("frontier", map, kRobot);
  ASSERT_EQ(t.kind, TargetKind::kFrontier);
  EXPECT_EQ(t.room, 3) << "(" << t.point.x() << ", " << t.point.y() << ")";
}

TEST(TargetStrategy, FrontierMeasuresByPathNotByStraightLine) {
  // Beside the wall between A and B: room B's new frontier is the nearest in
  // a straight line (1.8 m), room A's by path (4.5 m against ~22 m).
  const world_model::HybridMap map = handmadeMap(false, true);
  const Pose2 by_the_wall{9.2, 5.4, -M_PI / 2};
  const Target t = choose("frontier", map, by_the_wall);
  EXPECT_EQ(t.room, 1) << "(" << t.point.x() << ", " << t.point.y() << ")";
}

TEST(TargetStrategy, GreedySegAndTsppcFinishTheRobotsRoomFirst) {
  const world_model::HybridMap map = handmadeMap(true);
  for (const char* s : {"greedy_seg", "tsppc"}) {
    const Target t = choose(s, map, kRobot);
    ASSERT_EQ(t.kind, TargetKind::kFrontier) << s;
    EXPECT_EQ(t.room, 1) << s << ": (" << t.point.x() << ", " << t.point.y() << ")";
  }
  // In the corridor by room B's door, room B's frontier is the nearest
  // (~7.5 m by path, the corridor's ~9.5 m): frontier takes it, greedy_seg
  // finishes its segment, the corridor, first.
  const world_model::HybridMap short_b = handmadeMap(false);
  const Pose2 by_b_door{12.8, 9.2, M_PI};
  EXPECT_EQ(choose("frontier", short_b, by_b_door).room, 2);
  EXPECT_EQ(choose("greedy_seg", short_b, by_b_door).room, 3);
  // tsppc too, by default (corridor_first: T2 is the segment the robot
  // stands in, corridor or not); as in the paper (the corridor last, T4)
  // it goes into room B or room A first.
  EXPECT_EQ(choose("tsppc", short_b, by_b_door).room, 3);
  SkillsOptions paper;
  paper.targets.corridor_first = false;
  Chooser c(paper, short_b, by_b_door);
  EXPECT_NE(c.select().room, 3);
}

TEST(TargetStrategy, ExploreLiteTradesSizeAgainstDistance) {
  // The long frontier in room B outweighs its distance (3·0.05·d − 1·L, L in metres)...
  const Target far = choose("explore_lite", handmadeMap(true), kRobot);
  EXPECT_EQ(far.room, 2) << "(" << far.point.x() << ", " << far.point.y() << ")";
  // ...a short one there does not: then the nearest in a straight line (the corridor's, 4.3 m, before room A's 8.3 m).
  const Target near = choose("explore_lite", handmadeMap(false), kRobot);
  EXPECT_EQ(near.room, 3) << "(" << near.point.x() << ", " << near.point.y() << ")";
}

TEST(TargetStrategy, ExploreLiteBlacklistsAGoalWithoutProgressAfterItsTimeout) {
  const world_model::HybridMap map = handmadeMap(true);
  Chooser c(withStrategy("explore_lite"), map, kRobot);
  // The robot does not move: the same goal, no nearer, every 3 s.
  int first_room = -1, changed_at = -1;
  for (int k = 0; k <= 15; ++k) {
    c.in.now = 3.0 * k;
    const Target t = c.select();
    c.selector.commit();
    if (k == 0) first_room = t.room;
    if (changed_at < 0 && t.room != first_room) changed_at = k;
  }
  EXPECT_EQ(first_room, 2);
  // Blacklisted once more than progress_timeout (30 s) has passed without progress.
  EXPECT_EQ(changed_at, 11);
  // A selection not committed (cancelled on a worker) changes nothing.
  Chooser fresh(withStrategy("explore_lite"), map, kRobot);
  for (int k = 0; k <= 15; ++k) {
    fresh.in.now = 3.0 * k;
    fresh.select();
  }
  fresh.in.now = 48.0;
  EXPECT_EQ(fresh.select().room, 2);
}

TEST(TargetStrategy, ExploreLiteIgnoresFrontiersBelowItsMinimumSize) {
  world_model::HybridMap map = handmadeMap(false);
  // Only short pieces (0.5 m < min_frontier_size 0.75 m): nothing to choose.
  for (world_model::Frontier& f : map.frontiers) f.cells.resize(5);
  const Target t = choose("explore_lite", map, kRobot);
  EXPECT_EQ(t.kind, TargetKind::kNone);
}

TEST(TargetStrategy, FaelToursByGainAndTravelTime) {
  SelectionStats st;
  const Target t = choose("fael", handmadeMap(true), kRobot, &st);
  ASSERT_EQ(t.kind, TargetKind::kFrontier);
  // Its tour holds every frontier, the first is its choice.
  ASSERT_EQ(st.tour.size(), 3u);
  EXPECT_EQ((st.tour.front().point - t.point).norm(), 0.0);
  // Room B's large unknown strip is worth the long way only later: first one
  // of the near ones (no room information: the corridor may come first).
  EXPECT_NE(t.room, 2);
  // A steep discount (λ = 2 /s): the viewpoint reached soonest comes first
  // whatever its gain — the corridor's, by travel time with the turn towards it.
  const world_model::HybridMap map = handmadeMap(true);
  SkillsOptions options = withStrategy("fael");
  options.targets.fael.lambda = 2.0;
  EXPECT_EQ(Chooser(options, map, kRobot).select().room, 3);
  // With λ = 0 (no discount), the largest gain comes first.
  options.targets.fael.lambda = 0.0;
  EXPECT_EQ(Chooser(options, map, kRobot).select().room, 2);
}

TEST(TargetStrategy, TsppcLeavesSmallPocketsForLastWhenAsked) {
  world_model::HybridMap map = handmadeMap(true);
  // Room A's frontier borders a 2 m² pocket (a shadow behind furniture).
  map.frontiers[0].pocket_area = 2.0;
  SelectionStats st;
  EXPECT_EQ(choose("tsppc", map, kRobot, &st).room, 1);  // off by default: T2 first
  SkillsOptions options;
  options.targets.pocket_area = 4.0;
  options.targets.later_groups_in_tour = true;  // to see where the pocket goes in the tour
  Chooser c(options, map, kRobot);
  const Target t = c.select();
  EXPECT_NE(t.room, 1);
  EXPECT_EQ(c.selector.lastStats().groups[5], 1);
  ASSERT_FALSE(c.selector.lastStats().tour.empty());
  EXPECT_EQ(c.selector.lastStats().tour.back().room, 1) << "the pocket comes last";
  // A larger pocket (the unseen part of a room) is a frontier like any other.
  map.frontiers[0].pocket_area = 6.0;
  EXPECT_EQ(c.select().room, 1);
}

// By default the tour runs through the first group with a target only (the
// robot's room here); with later_groups_in_tour, as in the paper, through
// every group in their order.
TEST(TargetStrategy, TsppcToursTheFirstGroupOnlyUnlessAskedForAll) {
  const world_model::HybridMap map = handmadeMap(true);
  SkillsOptions options;
  Chooser first(options, map, kRobot);
  EXPECT_EQ(first.select().room, 1);
  const SelectionStats& a = first.selector.lastStats();
  ASSERT_FALSE(a.tour.empty());
  for (const Target& t : a.tour) EXPECT_EQ(t.group, 2) << "room " << t.room;
  EXPECT_GT(a.groups[3] + a.groups[4], 0) << "the other groups are counted, not toured";
  // Nor searched from: the robot's row and the toured targets' rows only.
  EXPECT_LE(a.oracle_rows, static_cast<int>(a.tour.size()) + 1);
  options.targets.later_groups_in_tour = true;
  Chooser all(options, map, kRobot);
  EXPECT_EQ(all.select().room, 1);
  const SelectionStats& b = all.selector.lastStats();
  EXPECT_EQ(static_cast<int>(b.tour.size()), b.groups[2] + b.groups[3] + b.groups[4]);
  EXPECT_GT(b.oracle_rows, a.oracle_rows);
  for (size_t i = 1; i < b.tour.size(); ++i) EXPECT_LE(b.tour[i - 1].group, b.tour[i].group) << i;
}

// tour_through_unknown: the legs between targets may cross unknown cells
// (the rooms' unseen parts lie between their frontiers), so the same tour
// costs less; the robot's own leg, and what is reachable, stay as they were.
TEST(TargetStrategy, TourCostsThroughTheUnknownAreShorterBetweenTargetsOnly) {
  // A 12 m x 12 m room, its middle (3..9 m) unseen; the robot south of it,
  // a frontier on its west face and one on its east face: 6 m apart across
  // the unknown, about 12 m around it through the known floor. In the
  // unknown's middle a seen pocket (4.4..7.6 m) with a frontier: reachable
  // only through the unknown.
  OccupancyGrid2D band = testing::scene(12.0, 12.0, 0.1, {});
  for (int y = 0; y < band.height; ++y)
    for (int x = 0; x < band.width; ++x) {
      const Vec2 c = band.center(x, y);
      const bool pocket = c.x() > 4.4 && c.x() < 7.6 && c.y() > 4.4 && c.y() < 7.6;
      if (c.x() > 3.0 && c.x() < 9.0 && c.y() > 3.0 && c.y() < 9.0 && !pocket)
        band.cells[static_cast<size_t>(y) * band.width + x] = Cell::kUnknown;
    }
  const world_model::HybridMap map = oneRoomMap(band, {2.9, 9.1, 4.5}, 6.0);
  const Pose2 robot{6.0, 1.5, M_PI};
  SkillsOptions options;
  Chooser known(options, map, robot);
  known.select();
  options.selection.tour_through_unknown = true;
  Chooser open(options, map, robot);
  open.select();
  const SelectionStats& k = known.selector.lastStats();
  const SelectionStats& o = open.selector.lastStats();
  ASSERT_EQ(k.targets, 2) << k.dropped_no_goal << " without a goal, " << k.dropped_unreachable << " unreachable";
  EXPECT_EQ(o.targets, 2);
  // The pocket's frontier: no way there for the robot, either way.
  EXPECT_EQ(k.dropped_unreachable, 1);
  EXPECT_EQ(o.dropped_unreachable, 1);
  // The same first leg (the robot's, in the known space); the second leg
  // across the unknown instead of around it.
  EXPECT_LT(o.tour_cost, k.tour_cost - 3.0) << "known " << k.tour_cost << ", through the unknown " << o.tour_cost;
  EXPECT_GT(o.tour_cost, 5.0 + 5.5);
}

// forwardTurnLength against a brute-force search: turn left or right at the
// radius in small steps until the heading points at the target, then drive
// straight; the shortest of those.
TEST(TargetStrategy, ForwardTurnLengthIsTheShortestTurnThenStraight) {
  const double r = 1.43;
  auto brute = [&](const Pose2& from, const Vec2& to) {
    double best = std::numeric_limits<double>::infinity();
    for (double side : {1.0, -1.0}) {
      const Vec2 centre = from.transform({0.0, side * r});
      for (double a = 0.0; a < 2.0 * M_PI; a += 1e-5) {
        const double yaw = from.yaw + side * a;
        const Vec2 p = centre + r * Vec2(std::sin(yaw) * side, -std::cos(yaw) * side);
        const Vec2 to_target = to - p;
        const double along = to_target.x() * std::cos(yaw) + to_target.y() * std::sin(yaw);
        const double across = -to_target.x() * std::sin(yaw) + to_target.y() * std::cos(yaw);
        if (along >= 0.0 && std::abs(across) < 2e-4) {
          best = std::min(best, r * a + to_target.norm());
          break;
        }
      }
    }
    return best;
  };
  const Pose2 from{1.0, -2.0, 0.7};
  // Ahead: the straight distance; behind: about π·r more; beside, on the
  // circle's top: half a circle.
  EXPECT_NEAR(forwardTurnLength(from, from.transform({5.0, 0.0}), r), 5.0, 1e-9);
  EXPECT_NEAR(forwardTurnLength(from, from.transform({0.0, 2.0 * r}), r), M_PI * r, 1e-6);
  const double behind = forwardTurnLength(from, from.transform({-10.0, 0.0}), r);
  EXPECT_GT(behind, 10.0 + M_PI * r - 0.01);
  EXPECT_LT(behind, 10.0 + M_PI * r + 0.5);
  // Points all round, near (inside a turning circle too) and far.
  for (const Vec2& local : {Vec2(3.0, 1.0), Vec2(-2.0, 0.5), Vec2(0.5, 1.0), Vec2(0.2, -2.0), Vec2(-6.0, -4.0),
                            Vec2(1.0, -0.3), Vec2(-0.5, 2.5)}) {
    const Vec2 to = from.transform(local);
    EXPECT_NEAR(forwardTurnLength(from, to, r), brute(from, to), 2e-3) << local.x() << ", " << local.y();
    EXPECT_GE(forwardTurnLength(from, to, r), (to - from.position()).norm() - 1e-9);
  }
}

// targets.first_leg_turn: in a room with a frontier 2.5 m behind the robot
// and one 3.5 m ahead, the paper's path lengths send it to the one behind
// first (2.5 + 6 < 3.5 + 6); what the car-like base pays to turn round makes
// the one ahead first.
TEST(TargetStrategy, TsppcWithTheFirstLegsTurnTakesTheTargetAheadFirst) {
  const world_model::HybridMap map = oneRoomMap(testing::scene(14.0, 6.0, 0.1, {}), {3.5, 9.5}, 3.0);
  const Pose2 robot{6.0, 3.0, 0.0};
  SkillsOptions options;
  options.targets.first_leg_turn = 0.0;
  EXPECT_LT(Chooser(options, map, robot).select().point.x(), 6.0) << "path lengths only: the one behind";
  options.targets.first_leg_turn = 1.0;
  Chooser turn(options, map, robot);
  EXPECT_GT(turn.select().point.x(), 6.0) << "with the turn: the one ahead";
  ASSERT_EQ(turn.selector.lastStats().tour.size(), 2u);
  // Facing the other way, the one behind is now ahead.
  EXPECT_LT(Chooser(options, map, Pose2{6.0, 3.0, M_PI}).select().point.x(), 6.0);
}

// targets.tour_horizon: the tour runs through the targets at most this much
// farther by path than the nearest; 0 (the paper's) tours them all.
TEST(TargetStrategy, TsppcWithAHorizonToursOnlyTheTargetsNearTheNearest) {
  const world_model::HybridMap map = oneRoomMap(testing::scene(16.0, 6.0, 0.1, {}), {4.5, 6.0, 13.5}, 3.0);
  const Pose2 robot{2.0, 3.0, 0.0};
  SkillsOptions options;
  Chooser all(options, map, robot);
  all.select();
  EXPECT_EQ(all.selector.lastStats().tour.size(), 3u);
  options.targets.tour_horizon = 4.0;
  Chooser near(options, map, robot);
  EXPECT_LT(near.select().point.x(), 7.0);
  ASSERT_EQ(near.selector.lastStats().tour.size(), 2u);
  for (const Target& t : near.selector.lastStats().tour) EXPECT_LT(t.point.x(), 7.0);
}

// targets.later_legs_weight: frontiers at x = 3, 7, 9 and 11 (their goals
// 0.95 m on), the robot at x = 6.5. The paper's open tour starts at the far
// one behind (2.55 + 8 m against 1.45 + 12 m from the nearest); with the
// legs between targets at a tenth of their length the nearest comes first
// (1.45 + 1.2 against 2.55 + 0.8).
TEST(TargetStrategy, TsppcWithLighterLaterLegsTakesTheNearestFirst) {
  const world_model::HybridMap map = oneRoomMap(testing::scene(14.0, 6.0, 0.1, {}), {3.0, 7.0, 9.0, 11.0}, 3.0);
  const Pose2 robot{6.5, 3.0, 0.0};
  SkillsOptions options;
  EXPECT_LT(Chooser(options, map, robot).select().point.x(), 4.0) << "the paper's tour: the far end behind";
  options.targets.later_legs_weight = 0.1;
  Chooser light(options, map, robot);
  EXPECT_NEAR(light.select().point.x(), 7.0, 0.5) << "lighter later legs: the nearest";
  EXPECT_EQ(light.selector.lastStats().tour.size(), 4u);
  options.targets.later_legs_weight = 1.5;
  std::string why;
  EXPECT_FALSE(options.targets.isValid(&why));
  EXPECT_NE(why.find("later_legs_weight"), std::string::npos) << why;
}

TEST(TargetStrategy, UnknownStrategyIsRejectedByTheOptions) {
  TargetOptions o;
  o.strategy = "nearest";
  std::string why;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("tsppc | frontier | explore_lite | greedy_seg | fael"), std::string::npos) << why;
}

}  // namespace
}  // namespace trolleybot::skills
