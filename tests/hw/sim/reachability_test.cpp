#include "hw/sim/reachability.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "common/errors.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"
#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

constexpr double kAnyHeading = M_PI;

/// A 12 m x 8 m box split at x = 6 by a wall with a `door` wide opening from
/// y = 3.6 (between the wall's faces: a wall reaches half its thickness past
/// its end points); with `strip`, a second wall at x = 7.2 makes the far side a 1 m
/// wide strip along y that a car entering through the door would have to
/// turn 90 degrees in.
World doorWorld(double door, bool strip) {
  World w = testing::boxRoom(12.0, 8.0);
  w.solids.push_back(Prism::wall({6.0, 0.0}, {6.0, 3.5}, 0.2));
  w.solids.push_back(Prism::wall({6.0, 3.6 + door + 0.1}, {6.0, 8.0}, 0.2));
  if (strip) w.solids.push_back(Prism::wall({7.2, 0.0}, {7.2, 8.0}, 0.2));
  w.start = {2.0, 4.0, 0.0};
  w.dock = {{3.0, 1.5, 0.0}, 0.8};
  return w;
}

CarReachability bareReach(const World& w, const FloorGrid& g) {
  const RobotBase base;
  return CarReachability(g, bodyRectangle(base), turningRadius(base), {w.start});
}

TEST(CarReachability, DrivesThroughADoorWiderThanTheBody) {
  const World w = doorWorld(0.9, false);
  const FloorGrid g(w, 0.1, false);
  const CarReachability r = bareReach(w, g);
  EXPECT_TRUE(r.reached({3.0, 4.0, 0.0}, 0.3));
  EXPECT_TRUE(r.reached({9.0, 4.0, 0.0}, kAnyHeading));  // beyond the door
  EXPECT_TRUE(r.reached({9.0, 6.5, M_PI / 2}, 0.3));     // and turning there
  EXPECT_TRUE(r.fits({3.0, 4.0, 0.0}));
  EXPECT_FALSE(r.fits({5.5, 2.0, 0.0}));  // the body would be in the wall
  // A door narrower than the body with its margins (0.6 m + 2 x (2 cm bulge +
  // 3 cm margin)) is shut.
  const World narrow = doorWorld(0.66, false);
  const FloorGrid gn(narrow, 0.1, false);
  const CarReachability rn = bareReach(narrow, gn);
  EXPECT_TRUE(rn.reached({3.0, 4.0, 0.0}, 0.3));
  EXPECT_FALSE(rn.reached({9.0, 4.0, 0.0}, kAnyHeading));
}

TEST(CarReachability, KeepsOutOfAStripTheBodyCannotTurnInThatADiscEnters) {
  const World w = doorWorld(0.9, true);
  const FloorGrid g(w, 0.1, false);
  // A disc of the body's half width plus 0.1 m goes through the door and
  // along the strip.
  const RobotBase base;
  const auto disc = g.floodFill(g.clearanceMask(base.width / 2 + 0.1), w.start.position());
  ASSERT_TRUE(disc[g.cellIndex({6.6, 1.0})]);
  ASSERT_TRUE(disc[g.cellIndex({6.6, 7.0})]);
  // The car-like body does not.
  const CarReachability r = bareReach(w, g);
  EXPECT_TRUE(r.reached({3.0, 4.0, M_PI}, 0.3));
  EXPECT_FALSE(r.reached({6.6, 1.0, M_PI / 2}, kAnyHeading));
  EXPECT_FALSE(r.reached({6.6, 7.0, M_PI / 2}, kAnyHeading));
  EXPECT_GT(r.states(), 1000u);
}

TEST(CarReachability, TheDrivableFloorLeavesOutTheStrip) {
  const World open = doorWorld(0.9, false), strip = doorWorld(0.9, true);
  const RobotBase base;
  const FloorGrid go(open, 0.1, false), gs(strip, 0.1, false);
  const auto d_open = drivableFloor(go, open, base), d_strip = drivableFloor(gs, strip, base);
  EXPECT_TRUE(d_open[go.cellIndex({9.0, 4.0})]);
  EXPECT_TRUE(d_open[go.cellIndex({1.0, 1.0})]);  // a corner of the first room, within a metre
  EXPECT_TRUE(d_strip[gs.cellIndex({1.0, 1.0})]);
  EXPECT_FALSE(d_strip[gs.cellIndex({6.6, 1.0})]);
  EXPECT_FALSE(d_strip[gs.cellIndex({6.6, 7.5})]);
  const auto count = [](const std::vector<uint8_t>& m) { return std::count(m.begin(), m.end(), 1); };
  // The first room (about 5.8 m x 7.8 m) is all drivable, the strip (1 m x 7.8 m) only by the door.
  EXPECT_NEAR(count(d_strip) * 0.01, 5.8 * 7.8, 3.0);
  EXPECT_GT(count(d_open) * 0.01, 5.8 * 7.8 + 25.0);
}

TEST(CarReachability, TrolleysArePlacedWhereTheBodyCanFetchThem) {
  // The strip has free floor a disc reaches; no trolley goes there.
  World w = doorWorld(0.9, true);
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    World placed = w;
    placeTrolleys(placed, 2, seed, RobotBase{});
    ASSERT_EQ(placed.trolleys.size(), 2u);
    for (const auto& t : placed.trolleys) EXPECT_LT(t.pose.x, 6.0) << "seed " << seed;
  }
  // With the first room walled up to a 1.5 m box around the start there is
  // nowhere to fetch one from: a clear error, not a trolley in the strip.
  World boxed = w;
  boxed.solids.push_back(Prism::wall({0.0, 2.5}, {4.0, 2.5}, 0.2));
  boxed.solids.push_back(Prism::wall({4.0, 2.5}, {4.0, 8.0}, 0.2));
  boxed.dock = {{1.5, 1.2, 0.0}, 0.5};
  EXPECT_THROW(placeTrolleys(boxed, 1, 1, RobotBase{}), InputError);
}

TEST(CarReachability, NoTrolleyIsParkedWhereItCutsOffATrolleysApproach) {
  // With every trolley standing, the far end of each one's approach lane
  // (1.5 m behind its grasp pose) is still reached from the start. Office
  // seed 8 once parked one just inside a room's only door with its handle
  // towards the room: the robot found it from the corridor and could
  // neither get behind it nor into the room.
  const RobotBase base;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    GeneratorOptions options;
    options.seed = seed;
    options.trolleys = 4;
    const World w = generateOffice(options);
    const FloorGrid g(w, 0.1, true);
    const auto reach = g.floodFill(g.clearanceMask(base.width / 2 + 0.1), w.start.position());
    for (size_t i = 0; i < w.trolleys.size(); ++i) {
      const Pose2 h = TrolleyModel::handlePose(w.trolleys[i].pose);
      const int cell = g.cellIndex(h.transform({-(base.front_overhang + 1.5), 0.0}));
      ASSERT_GE(cell, 0);
      EXPECT_TRUE(reach[cell]) << "office seed " << seed << ": trolley " << i << " at (" << h.x << ", " << h.y
                               << ") has its approach cut off";
    }
  }
}

// A trolley someone moved is judged where it was left: in the open it can
// be fetched; across the 1 m strip, with its handle against a wall or
// beyond a wall it cannot. The report counts only the former as
// reachable (the fault benches' "every trolley that stays reachable").
TEST(CarReachability, AMovedTrolleyIsFetchableOnlyWhereTheBaseCanTakeItFrom) {
  const World w = doorWorld(2.0, true);
  const std::vector<bool> f = fetchableAt(w, RobotBase{},
                                          {{4.0, 6.0, 0.0},            // open floor, handle to the start
                                           {6.6, 1.0, M_PI / 2},       // in the strip, across it
                                           {0.5 + 0.35, 6.0, 0.0},     // its handle at the west wall
                                           {11.0 - 0.35, 6.0, 0.0}});  // beyond the strip's wall, closed off
  ASSERT_EQ(f.size(), 4u);
  EXPECT_TRUE(f[0]);
  EXPECT_FALSE(f[1]);
  EXPECT_FALSE(f[2]);
  EXPECT_FALSE(f[3]);
  EXPECT_TRUE(fetchableAt(w, RobotBase{}, {}).empty());
}

}  // namespace
}  // namespace trolleybot::hw::sim
