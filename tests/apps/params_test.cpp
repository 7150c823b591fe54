#include "apps/params.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/errors.h"

namespace trolleybot::apps {
namespace {

const std::string kParams = std::string(TROLLEYBOT_SOURCE_DIR) + "/config/params.yaml";

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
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
  EXPECT_DOUBLE_EQ(p.sim.base.max_speed, 1.5);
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

TEST(Params, UnknownKeyNamesFileLineAndKey) {
  const std::string path = writeTemp("trolleybot_params_bad.yaml",
                                     "world_model:\n  wall_separator:\n    lambda1: 0.8\n    dthresh: 1.0\n");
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

TEST(Params, OutOfRangeAndWrongTypeValues) {
  const std::string neg = writeTemp("trolleybot_params_neg.yaml", "sim:\n  base:\n    max_speed: -1\n");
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

}  // namespace
}  // namespace trolleybot::apps
