#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "common/errors.h"
#include "hw/sim/coverage.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "tests/support/temp_dir.h"

namespace trolleybot::hw::sim {
namespace {

const char* kRoom = R"(name: two_rooms
ceiling:
  height: 3.0
  regions:
    - {polygon: [[5, 0], [10, 0], [10, 6], [5, 6]], height: 4.5}
walls:
  - {from: [0, 0], to: [10, 0], thickness: 0.2}
  - {from: [10, 0], to: [10, 6]}
  - {from: [10, 6], to: [0, 6]}
  - {from: [0, 6], to: [0, 0]}
  - {from: [5, 0], to: [5, 2.5]}
  - {from: [5, 3.7], to: [5, 6]}
obstacles:
  - {shape: box, center: [2, 4.5], size: [1.2, 0.6], height: 0.75}
  - {shape: cylinder, center: [7.5, 3], radius: 0.3, height: ceiling, class: pillar}
trolleys:
  - {pose: [8, 1.5, 1.57]}
dock: {pose: [1, 1, 0], radius: 0.8}
start: [1.5, 3, 0]
)";

std::string expectError(const std::string& text) {
  try {
    parseWorldYaml(text, "w.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return "";
}

TEST(WorldYaml, LoadsEveryElement) {
  const World w = parseWorldYaml(kRoom, "w.yaml");
  EXPECT_EQ(w.name, "two_rooms");
  EXPECT_EQ(w.solids.size(), 8u);
  EXPECT_EQ(w.trolleys.size(), 1u);
  EXPECT_DOUBLE_EQ(w.ceilingAt({2, 2}), 3.0);
  EXPECT_DOUBLE_EQ(w.ceilingAt({7, 2}), 4.5);
  EXPECT_EQ(w.solids[7].label, PointClass::kPillar);
  EXPECT_TRUE(std::isinf(w.solids[7].z_max));
  EXPECT_DOUBLE_EQ(w.solids[6].z_max, 0.75);
  EXPECT_DOUBLE_EQ(w.dock.radius, 0.8);
}

TEST(WorldYaml, SaveAndLoadRoundTrip) {
  const World a = parseWorldYaml(kRoom, "w.yaml");
  const testsupport::TempDir tmp;
  const std::string path = tmp.file("roundtrip.yaml");
  saveWorldYaml(a, path);
  const World b = loadWorldYaml(path);
  ASSERT_EQ(a.solids.size(), b.solids.size());
  for (size_t i = 0; i < a.solids.size(); ++i) {
    EXPECT_NEAR((a.solids[i].center - b.solids[i].center).norm(), 0.0, 1e-4);
    EXPECT_EQ(a.solids[i].label, b.solids[i].label);
  }
  ASSERT_EQ(b.trolleys.size(), 1u);
  EXPECT_NEAR(b.trolleys[0].pose.yaw, 1.57, 1e-6);
  EXPECT_EQ(b.ceiling_regions.size(), 1u);
  std::remove(path.c_str());
}

TEST(WorldYaml, SyntaxErrorNamesLine) {
  const std::string msg = expectError("name: x\nwalls: [\n");
  EXPECT_NE(msg.find("w.yaml:"), std::string::npos) << msg;
}

TEST(WorldYaml, UnknownKeyNamesKeyAndLine) {
  std::string text = kRoom;
  text.replace(text.find("radius: 0.3,"), 12, "raduis: 0.3,");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("raduis"), std::string::npos) << msg;
  EXPECT_NE(msg.find("w.yaml:15"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'radius'"), std::string::npos) << msg;
}

TEST(WorldYaml, NegativeSizeIsRejected) {
  std::string text = kRoom;
  text.replace(text.find("size: [1.2, 0.6]"), 16, "size: [-1.2, 0.6]");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("size must be positive"), std::string::npos) << msg;
  EXPECT_NE(msg.find("obstacles[0].size"), std::string::npos) << msg;
}

TEST(WorldYaml, TrolleyInsideAWallIsRejected) {
  std::string text = kRoom;
  text.replace(text.find("pose: [8, 1.5, 1.57]"), 20, "pose: [5, 1.0, 0.0]");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("trolley 0 overlaps a wall"), std::string::npos) << msg;
  EXPECT_NE(msg.find("w.yaml:17"), std::string::npos) << msg;
}

TEST(WorldYaml, MissingDockUnknownShapeAndClass) {
  std::string no_dock = kRoom;
  no_dock.erase(no_dock.find("dock:"), no_dock.find("start:") - no_dock.find("dock:"));
  EXPECT_NE(expectError(no_dock).find("dock"), std::string::npos);
  std::string shape = kRoom;
  shape.replace(shape.find("shape: box"), 10, "shape: cone");
  EXPECT_NE(expectError(shape).find("unknown shape 'cone'"), std::string::npos);
  std::string cls = kRoom;
  cls.replace(cls.find("class: pillar"), 13, "class: column");
  EXPECT_NE(expectError(cls).find("unknown class 'column'"), std::string::npos);
  EXPECT_NE(expectError("name: empty\ndock: {pose: [0,0,0]}\nstart: [0,0,0]\n").find("no walls"), std::string::npos);
}

TEST(WorldSpec, BadSpecsGiveClearErrors) {
  EXPECT_THROW(loadWorld("gen:airport"), InputError);
  EXPECT_THROW(loadWorld("gen:office?seed=abc"), InputError);
  EXPECT_THROW(loadWorld("gen:office?colour=red"), InputError);
  EXPECT_THROW(loadWorld("/nonexistent/world.yaml"), InputError);
  EXPECT_THROW(loadWorld("world.txt"), InputError);
  try {
    loadWorld("gen:office?trolleys=-1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'trolleys'"), std::string::npos) << e.what();
  }
}

/// Every number and name of `a` reads back exactly from its export.
void expectSameWorld(const World& a, const World& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.bounds_min, b.bounds_min);
  EXPECT_EQ(a.bounds_max, b.bounds_max);
  EXPECT_EQ(a.default_ceiling, b.default_ceiling);
  ASSERT_EQ(a.solids.size(), b.solids.size());
  for (size_t i = 0; i < a.solids.size(); ++i) {
    EXPECT_EQ(a.solids[i].center, b.solids[i].center) << i;
    EXPECT_EQ(a.solids[i].half_extent, b.solids[i].half_extent) << i;
    EXPECT_EQ(a.solids[i].yaw, b.solids[i].yaw) << i;
    EXPECT_EQ(a.solids[i].radius, b.solids[i].radius) << i;
    EXPECT_EQ(a.solids[i].z_min, b.solids[i].z_min) << i;
    EXPECT_EQ(a.solids[i].z_max, b.solids[i].z_max) << i;
    EXPECT_EQ(a.solids[i].label, b.solids[i].label) << i;
  }
  ASSERT_EQ(a.trolleys.size(), b.trolleys.size());
  for (size_t i = 0; i < a.trolleys.size(); ++i) {
    EXPECT_EQ(a.trolleys[i].pose.x, b.trolleys[i].pose.x);
    EXPECT_EQ(a.trolleys[i].pose.yaw, b.trolleys[i].pose.yaw);
  }
  EXPECT_EQ(a.start.x, b.start.x);
  EXPECT_EQ(a.start.yaw, b.start.yaw);
  EXPECT_EQ(a.dock.pose.y, b.dock.pose.y);
  EXPECT_EQ(a.dock.radius, b.dock.radius);
  ASSERT_EQ(a.doors.size(), b.doors.size());
  for (size_t i = 0; i < a.doors.size(); ++i) {
    EXPECT_EQ(a.doors[i].a, b.doors[i].a) << i;
    EXPECT_EQ(a.doors[i].b, b.doors[i].b) << i;
    EXPECT_EQ(a.doors[i].height, b.doors[i].height) << i;
  }
}

TEST(WorldYaml, ExportedWorldsSimulateExactlyLikeTheOriginal) {
  const testsupport::TempDir tmp;
  for (const std::string spec : {"gen:office?seed=2&trolleys=3", "gen:terminal?seed=1&trolleys=4"}) {
    const World a = loadWorld(spec);
    saveWorldYaml(a, tmp.file("w.yaml"));
    const World b = loadWorld(tmp.file("w.yaml"));
    expectSameWorld(a, b);
    // The same reachable floor and the same first scan.
    const Simulator sa(a, SimOptions{}, 7), sb(b, SimOptions{}, 7);
    EXPECT_EQ(sa.coverage().reachableArea(), sb.coverage().reachableArea()) << spec;
    EXPECT_EQ(sa.lastScan()->scan.range, sb.lastScan()->scan.range) << spec;
  }
}

TEST(WorldYaml, DoorwaysAreReadRecordedByTheGeneratorsAndCheckedAtTheirKey) {
  std::string text = kRoom;
  text += "doors:\n  - {from: [5, 2.5], to: [5, 3.7]}\n";
  const World w = parseWorldYaml(text, "w.yaml");
  ASSERT_EQ(w.doors.size(), 1u);
  EXPECT_NEAR(w.doors[0].width(), 1.2, 1e-9);
  EXPECT_EQ(w.doors[0].height, 2.1);
  // The generators record the gaps they leave in their walls.
  EXPECT_GE(loadWorld("gen:office?seed=2&trolleys=3").doors.size(), 4u);
  EXPECT_GE(loadWorld("gen:terminal?seed=1&trolleys=2").doors.size(), 4u);
  // Too narrow to be a doorway: refused at its key and line.
  const std::string bad = expectError(kRoom + std::string("doors:\n  - {from: [5, 2.5], to: [5, 2.6]}\n"));
  EXPECT_NE(bad.find("doorway must be at least 0.3 m wide"), std::string::npos) << bad;
  EXPECT_NE(bad.find("w.yaml:21: key 'doors[0]'"), std::string::npos) << bad;
}

TEST(WorldYaml, NamesWithControlCharactersAreQuoted) {
  World w = parseWorldYaml(kRoom, "w.yaml");
  w.name = "lab \"B\"\n\tfloor: 2 # east";
  const testsupport::TempDir tmp;
  saveWorldYaml(w, tmp.file("w.yaml"));
  EXPECT_EQ(loadWorldYaml(tmp.file("w.yaml")).name, w.name);
}

TEST(WorldYaml, FarAwayCoordinatesAreRejectedWhereTheyAreRead) {
  std::string text = kRoom;
  text.replace(text.find("to: [10, 0], thickness"), 11, "to: [0, 1e7]");
  const std::string msg = expectError(text);
  EXPECT_NE(msg.find("w.yaml:7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("walls[0].to"), std::string::npos) << msg;
  EXPECT_NE(msg.find("within 2000 m of the origin"), std::string::npos) << msg;
  std::string huge = kRoom;
  huge.replace(huge.find("center: [2, 4.5]"), 16, "center: [1e12, 4.5]");
  EXPECT_NE(expectError(huge).find("obstacles[0].center"), std::string::npos);
}

TEST(WorldYaml, PosesOutsideTheBuildingAreRejectedAtTheirKey) {
  std::string trolley = kRoom;
  trolley.replace(trolley.find("pose: [8, 1.5, 1.57]"), 20, "pose: [30, 1.5, 1.57]");
  std::string msg = expectError(trolley);
  EXPECT_NE(msg.find("w.yaml:17: key 'trolleys[0]'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lies outside the building"), std::string::npos) << msg;
  std::string start = kRoom;
  start.replace(start.find("start: [1.5, 3, 0]"), 18, "start: [-40, 3, 0]");
  msg = expectError(start);
  EXPECT_NE(msg.find("key 'start'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the start pose lies outside the building"), std::string::npos) << msg;
  std::string dock = kRoom;
  dock.replace(dock.find("pose: [1, 1, 0]"), 15, "pose: [1, 60, 0]");
  msg = expectError(dock);
  EXPECT_NE(msg.find("key 'dock'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the dock lies outside the building"), std::string::npos) << msg;
}

TEST(WorldYaml, SolidsAboveTheCeilingAndCeilingsBelowTheLidarAreRejected) {
  std::string above = kRoom;
  above.replace(above.find("height: 0.75}"), 13, "height: 0.5, z_min: 3.2}");
  const std::string msg = expectError(above);
  EXPECT_NE(msg.find("obstacles[0]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("above the ceiling"), std::string::npos) << msg;
  std::string low = kRoom;
  low.replace(low.find("height: 3.0"), 11, "height: 0.9");
  const World w = parseWorldYaml(low, "w.yaml");
  try {
    Simulator sim(w, SimOptions{}, 1);
    FAIL() << "a 0.9 m ceiling is below the 1 m LiDAR";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the ceiling (0.90 m) is not above the LiDAR (mounted at 1.00 m"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace trolleybot::hw::sim
