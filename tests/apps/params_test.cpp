#include "apps/params.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <sstream>

#include "common/errors.h"
#include "tests/support/temp_dir.h"

namespace trolleybot::apps {
namespace {

const std::string kParams = std::string(TROLLEYBOT_SOURCE_DIR) + "/config/params.yaml";

std::string writeTemp(const std::string& name, const std::string& text) {
  static testsupport::TempDir dir;  // one per process, removed when it ends
  const std::string path = dir.file(name);
  std::ofstream(path) << text;
  return path;
}

TEST(Params, ShippedFileHoldsThePapersTableI) {
  const Params p = loadParams(kParams);
  const auto& wm = p.world_model;
  EXPECT_NEAR(wm.segmentation.ground_ceiling.theta_thresh, 6.0 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(wm.segmentation.ground_ceiling.h_thresh, 0.5);
  EXPECT_DOUBLE_EQ(wm.segmentation.wall_separator.lambda1, 0.8);
  EXPECT_DOUBLE_EQ(wm.segmentation.wall_separator.d_thresh, 1.0);
  EXPECT_DOUBLE_EQ(wm.proposals.s_lower, 0.25);
  EXPECT_DOUBLE_EQ(wm.proposals.s_upper, 0.5);
  EXPECT_DOUBLE_EQ(wm.proposals.v_lower, 0.25);
  EXPECT_DOUBLE_EQ(wm.proposals.v_upper, 0.5);
  EXPECT_DOUBLE_EQ(wm.proposals.i1_upper, 1.5);
  EXPECT_DOUBLE_EQ(wm.proposals.i2_lower, 1.0);
  EXPECT_DOUBLE_EQ(p.skills.targets.lambda2, 0.8);
  EXPECT_DOUBLE_EQ(p.robot.base.max_speed, 1.5);
  EXPECT_DOUBLE_EQ(p.sim.lidar.max_range, 10.0);
  EXPECT_EQ(p.sim.lidar.rows, 64);
  EXPECT_NEAR(p.sim.lidar.vertical_fov, M_PI / 2, 1e-12);
}

TEST(Params, OverridesApplyAndUnknownOverridesFail) {
  const Params p = loadParams(kParams, {"world_model.wall_separator.lambda1=0.85", "sim.lidar.cols=512"});
  EXPECT_DOUBLE_EQ(p.world_model.segmentation.wall_separator.lambda1, 0.85);
  EXPECT_EQ(p.sim.lidar.cols, 512);
  EXPECT_THROW(loadParams(kParams, {"world_model.wall_separator.lamda1=0.85"}), InputError);
  EXPECT_THROW(loadParams(kParams, {"lambda1"}), InputError);
  try {
    loadParams(kParams, {"world_model.wall_separator.lambda1=1.5"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lambda1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

TEST(Params, TheRobotSectionIsTheSimulatedRobot) {
  const Params p = loadParams(kParams, {"robot.base.width=0.7", "robot.lidar.mount_height=1.2", "robot.camera.range=4",
                                        "robot.gripper.offset=1.0"});
  EXPECT_DOUBLE_EQ(p.robot.base.width, 0.7);
  EXPECT_DOUBLE_EQ(p.robot.lidar.height, 1.2);
  EXPECT_DOUBLE_EQ(p.robot.camera.range, 4.0);
  EXPECT_DOUBLE_EQ(p.robot.gripper.offset, 1.0);
  // One robot: the simulator simulates the robot the planners plan for.
  EXPECT_DOUBLE_EQ(p.sim.robot.base.width, 0.7);
  EXPECT_DOUBLE_EQ(p.sim.robot.lidar.height, 1.2);
  EXPECT_DOUBLE_EQ(p.sim.robot.camera.range, 4.0);
  EXPECT_DOUBLE_EQ(p.sim.robot.gripper.offset, 1.0);
  // The old places of these keys are unknown now, not silently ignored.
  for (const char* old :
       {"sim.base.width=0.7", "sim.lidar.mount_height=1.2", "sim.camera.range=4", "sim.gripper.offset=1"})
    EXPECT_THROW(loadParams(kParams, {old}), InputError) << old;
}

TEST(Params, UnknownKeyNamesFileLineAndKey) {
  const std::string path =
      writeTemp("trolleybot_params_bad.yaml", "world_model:\n  wall_separator:\n    lambda1: 0.8\n    dthresh: 1.0\n");
  try {
    loadParams(path);
    FAIL();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path + ":4"), std::string::npos) << msg;
    EXPECT_NE(msg.find("world_model.wall_separator.dthresh"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'd_thresh'"), std::string::npos) << msg;
  }
}

// A file that gives only some keys (config/fast.yaml) keeps the built-in
// value of every other, and --set reaches every key, not only the file's;
// a bad value in the file still names the file's line.
TEST(Params, APartialFileKeepsTheRestAndSetReachesEveryKey) {
  const std::string path = writeTemp("trolleybot_params_partial.yaml", "sim:\n  lidar_rate: 5.0\n");
  const Params p = loadParams(path, {"world_model.mapper.latency_periods=1", "sim.lidar.cols=512"});
  const Params structs;
  EXPECT_DOUBLE_EQ(p.sim.lidar_rate, 5.0);
  EXPECT_EQ(p.world_model.mapper.latency_periods, 1);
  EXPECT_EQ(p.sim.lidar.cols, 512);
  EXPECT_DOUBLE_EQ(p.robot.base.max_steer, structs.robot.base.max_steer);
  EXPECT_THROW(loadParams(path, {"world_model.mapper.latency_period=1"}), InputError);
  const std::string bad =
      writeTemp("trolleybot_params_partial_bad.yaml", "sim:\n  lidar_rate: 5.0\n  control_rate: -2\n");
  try {
    loadParams(bad, {"world_model.mapper.latency_periods=1"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":3"), std::string::npos) << e.what();
  }
  // The shipped fast profile loads, pipelined.
  const Params fast = loadParams(std::string(TROLLEYBOT_SOURCE_DIR) + "/config/fast.yaml");
  EXPECT_EQ(fast.world_model.mapper.latency_periods, 2);
  EXPECT_TRUE(fast.world_model.mapper.prepare_thread);
}

TEST(Params, OutOfRangeAndWrongTypeValues) {
  const std::string neg = writeTemp("trolleybot_params_neg.yaml", "robot:\n  base:\n    max_speed: -1\n");
  EXPECT_THROW(loadParams(neg), InputError);
  const std::string interval =
      writeTemp("trolleybot_params_int.yaml", "world_model:\n  proposals:\n    s_thresh: [0.5, 0.25]\n");
  EXPECT_THROW(loadParams(interval), InputError);
  const std::string text = writeTemp("trolleybot_params_txt.yaml", "sim:\n  lidar:\n    rows: many\n");
  try {
    loadParams(text);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.lidar.rows"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadParams("/nonexistent/params.yaml"), InputError);
}

TEST(Params, TheBuiltInDefaultsAreTheStructsDefaultsAndTheShippedFile) {
  // "" reads the built-in defaults, generated from the option tables.
  const Params built_in = loadParams("");
  const Params shipped = loadParams(kParams);
  const Params structs;
  EXPECT_DOUBLE_EQ(built_in.world_model.segmentation.wall_separator.lambda1,
                   structs.world_model.segmentation.wall_separator.lambda1);
  EXPECT_DOUBLE_EQ(shipped.robot.base.max_steer, structs.robot.base.max_steer);
  EXPECT_EQ(shipped.world_model.proposals.min_cluster_points, structs.world_model.proposals.min_cluster_points);
  std::string why;
  EXPECT_TRUE(structs.world_model.isValid(&why)) << why;
  EXPECT_TRUE(structs.sim.isValid(&why)) << why;
}

TEST(Params, EveryDeclaredOptionCanBeSetAndIsRangeChecked) {
  // Walk the generated file: every scalar key can be overridden with its own
  // value, and a value far outside every range is refused naming the --set.
  std::ostringstream text;
  writeDefaultParams(text);
  std::istringstream in(text.str());
  std::vector<std::string> path;
  std::string line;
  int checked = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t indent = line.find_first_not_of(' ');
    const size_t colon = line.find(':');
    const std::string key = line.substr(indent, colon - indent);
    path.resize(indent / 2);
    path.push_back(key);
    std::string value = line.substr(colon + 1);
    value = value.substr(0, value.find('#'));
    value.erase(0, value.find_first_not_of(' '));
    value.erase(value.find_last_not_of(' ') + 1);
    if (value.empty()) continue;  // a section
    std::string dotted;
    for (const auto& p : path) dotted += (dotted.empty() ? "" : ".") + p;
    EXPECT_NO_THROW(loadParams("", {dotted + "=" + value})) << dotted;
    if (value == "true" || value == "false" || value[0] == '[') continue;
    try {
      loadParams("", {dotted + "=1e9"});
      ADD_FAILURE() << dotted << " accepted 1e9";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--set " + dotted + "=1e9: key '" + dotted + "'", 0), 0u) << e.what();
    }
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(Params, DuplicateKeysAndDirectoriesAreRejected) {
  const std::string dup = writeTemp("dup.yaml", "sim:\n  lidar_rate: 10\n  lidar_rate: 5\n");
  try {
    loadParams(dup);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dup + ":3: key 'sim.lidar_rate': given twice (first at line 2)"),
              std::string::npos)
        << e.what();
  }
  try {
    loadParams(std::filesystem::temp_directory_path().string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(Params, CrossFieldConstraintsHold) {
  EXPECT_THROW(loadParams("", {"world_model.proposals.min_height=0.5", "world_model.proposals.max_height=0.4"}),
               InputError);
  EXPECT_THROW(loadParams("", {"sim.control_rate=5"}), InputError);  // below the 10 Hz LiDAR
  hw::sim::SimOptions o;
  o.lidar.min_range = 20.0;
  std::string why;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("min_range"), std::string::npos) << why;
}

}  // namespace
}  // namespace trolleybot::apps
