// The mission over ROS (docs/ros.md): trolleybot_sim_node in lockstep behind
// the robot's topics and trolleybot_node with the default tree, in the
// two-room world whose one trolley is out of view from the start; started,
// paused, resumed, aborted and sent home over its services, with the robot's
// measured speed checked. Each test has its own roscore (ros_support.h).

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <nav_msgs/Odometry.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>

#include "tests/hw/ros/ros_support.h"
#include "tests/support/temp_dir.h"

namespace trolleybot {
namespace {

using testsupport::jsonField;
using testsupport::Process;
using testsupport::waitFor;

const std::string kWorld = std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml";

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The sim node and the mission node in lockstep, and what the test watches.
class RosMission : public ::testing::Test {
 protected:
  void launch(const std::vector<std::string>& node_args, const std::vector<std::string>& sim_args = {}) {
    std::vector<std::string> sim{TROLLEYBOT_SIM_NODE_BIN, "_world:=" + kWorld, "_pace:=lockstep",
                                 "_cmd_angle_instead_rotvel:=true"};
    sim.insert(sim.end(), sim_args.begin(), sim_args.end());
    sim_ = std::make_unique<Process>(sim, dir_.path() / "sim.log");
    std::vector<std::string> node{TROLLEYBOT_NODE_BIN,
                                  "_pace:=lockstep",
                                  "_cmd_angle_instead_rotvel:=true",
                                  "_topics/joint_states:=/joint_states",
                                  "_dock:=[1.6, 4.6, 3.14159]",
                                  "_progress:=0",
                                  "_out:=" + out()};
    node.insert(node.end(), node_args.begin(), node_args.end());
    node_args_ = node;
    node_ = std::make_unique<Process>(node, dir_.path() / "node.log");
    odom_ = nh_.subscribe<nav_msgs::Odometry>("/Odometry", 100, [this](const nav_msgs::OdometryConstPtr& m) {
      std::lock_guard<std::mutex> l(mu_);
      speed_ = m->twist.twist.linear.x;
      sim_time_ = m->header.stamp.toSec();
      max_speed_ = std::max(max_speed_, std::abs(speed_));
    });
    status_ = nh_.subscribe<std_msgs::String>("/trolleybot_node/status", 10, [this](const std_msgs::StringConstPtr& m) {
      std::lock_guard<std::mutex> l(mu_);
      status_text_ = m->data;
    });
  }
  std::string out() const { return (dir_.path() / "mission").string(); }
  std::string status(const std::string& key) {
    std::lock_guard<std::mutex> l(mu_);
    return jsonField(status_text_, key);
  }
  double speed() {
    std::lock_guard<std::mutex> l(mu_);
    return speed_;
  }
  double simTime() {
    std::lock_guard<std::mutex> l(mu_);
    return sim_time_;
  }
  /// Calls a Trigger service of the node; its answer.
  std_srvs::Trigger::Response call(const std::string& name) {
    const std::string srv = "/trolleybot_node/" + name;
    EXPECT_TRUE(::ros::service::waitForService(srv, ::ros::Duration(30.0))) << srv;
    std_srvs::Trigger t;
    EXPECT_TRUE(::ros::service::call(srv, t)) << srv;
    return t.response;
  }
  std::string logs() { return "--- node:\n" + node_->output() + "\n--- sim:\n" + sim_->output(); }
  /// Sim time over which the speed stays zero after the robot was told to stop.
  void expectStopsAndHolds(const char* why) {
    const double t0 = simTime();
    // Decelerating at max_decel 2 m/s² from at most 1.5 m/s: 0.75 s; a period of latency.
    ASSERT_TRUE(waitFor([&] { return std::abs(speed()) < 1e-6 && simTime() > t0; }, 30.0))
        << why << ": still moving at " << speed() << "\n"
        << logs();
    EXPECT_LT(simTime() - t0, 1.0) << why << ": took this long to stop";
    const double t1 = simTime();
    ASSERT_TRUE(waitFor([&] { return simTime() > t1 + 3.0 || std::abs(speed()) > 1e-6; }, 30.0));
    EXPECT_LT(std::abs(speed()), 1e-6) << why << ": moved while it should hold";
  }

  /// The mission node again, as launched with `extra` arguments more.
  std::unique_ptr<Process> nodeAgain(const std::vector<std::string>& extra, const std::string& log) {
    std::vector<std::string> args = node_args_;
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<Process>(args, dir_.path() / log);
  }

  testsupport::TempDir dir_;
  ::ros::NodeHandle nh_;
  std::vector<std::string> node_args_;
  std::unique_ptr<Process> sim_, node_;
  ::ros::Subscriber odom_, status_;
  std::mutex mu_;
  double speed_ = 0.0, sim_time_ = 0.0, max_speed_ = 0.0;
  std::string status_text_;
};

TEST_F(RosMission, FindAndFetchIsStartedPausedAndResumedOverRos) {
  launch({});
  // Not started: it waits, the robot does not move.
  ASSERT_TRUE(waitFor([&] { return status("state") == "waiting" && simTime() > 1000.5; }, 60.0)) << logs();
  EXPECT_EQ(std::abs(speed()), 0.0);
  EXPECT_TRUE(call("resume").message.find("not paused") != std::string::npos);
  ASSERT_TRUE(call("start").success);
  EXPECT_FALSE(call("start").success);  // already started
  ASSERT_TRUE(waitFor([&] { return std::abs(speed()) > 0.3; }, 60.0)) << logs();
  ASSERT_TRUE(call("pause").success);
  expectStopsAndHolds("paused");
  EXPECT_EQ(status("state"), "paused");
  ASSERT_TRUE(call("resume").success);
  ASSERT_TRUE(waitFor([&] { return std::abs(speed()) > 0.3; }, 60.0)) << "did not move again\n" << logs();
  const int rc = node_->wait(240.0);
  ASSERT_GE(rc, 0) << "the mission did not end\n" << logs();
  const std::string summary = readFile(out() + "/summary.json");
  EXPECT_EQ(jsonField(summary, "outcome"), "complete") << summary << logs();
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(jsonField(summary, "trolleys_collected"), "1") << summary;
  EXPECT_EQ(jsonField(summary, "holds"), "1") << summary;
  EXPECT_NE(summary.find("holding: paused by the operator"), std::string::npos);
  EXPECT_NE(summary.find("released trolley 0 at the dock"), std::string::npos) << summary;
  EXPECT_EQ(jsonField(summary, "cloud_layout").rfind("organized 64 x 1024", 0), 0u) << summary;
  EXPECT_TRUE(std::filesystem::exists(out() + "/map/meta.txt") || std::filesystem::exists(out() + "/map"));
  EXPECT_TRUE(std::filesystem::exists(out() + "/map.png"));
}

TEST_F(RosMission, ABadParameterIsRefusedWithItsNameBeforeAnythingMoves) {
  struct Case {
    std::string arg, expected;
  };
  for (const Case& c : {Case{"_skills/safety/margin:=-2", "skills.safety.margin"},
                        Case{"_skills/navigation/margin:=0.1", "unknown key 'skills.navigation.margin'"},
                        Case{"_pace:=warp", "/trolleybot_node/pace: expects realtime or lockstep, got 'warp'"},
                        Case{"_dock:=[1, 2]", "/trolleybot_node/dock: expects 3 numbers, got 2"},
                        Case{"_robot/base/wheelbase:=fast", "robot.base.wheelbase"}}) {
    Process node({TROLLEYBOT_NODE_BIN, c.arg, "_out:=" + out()}, dir_.path() / "bad.log");
    EXPECT_EQ(node.wait(60.0), 2) << c.arg << "\n" << node.output();
    EXPECT_NE(node.output().find(c.expected), std::string::npos) << c.arg << "\n" << node.output();
    ::ros::param::del("/trolleybot_node");  // private parameters outlive the node on the parameter server
  }
  // An earlier mission's report is not overwritten (unless ~force).
  std::filesystem::create_directories(out());
  std::ofstream(out() + "/summary.json") << "{}\n";
  Process node({TROLLEYBOT_NODE_BIN, "_out:=" + out()}, dir_.path() / "bad.log");
  EXPECT_EQ(node.wait(60.0), 2) << node.output();
  EXPECT_NE(node.output().find("holds an earlier mission's report (summary.json)"), std::string::npos) << node.output();
  EXPECT_NE(node.output().find("/trolleybot_node/force"), std::string::npos) << node.output();
  EXPECT_EQ(readFile(out() + "/summary.json"), "{}\n");
}

TEST_F(RosMission, AbortWhileHoldingPutsTheTrolleyDownAndSaysSo) {
  launch({"_autostart:=true"});
  ASSERT_TRUE(waitFor([&] { return status("holding") == "true"; }, 180.0)) << "never grasped\n" << logs();
  ASSERT_TRUE(call("abort").success);
  const int rc = node_->wait(60.0);
  EXPECT_EQ(rc, 130) << logs();
  const std::string summary = readFile(out() + "/summary.json");
  EXPECT_EQ(jsonField(summary, "outcome"), "aborted") << summary;
  EXPECT_NE(jsonField(summary, "put_down").find("put down at"), std::string::npos) << summary;
  // The base was told to stop: the last odometry the simulator sends is still.
  const double t = simTime();
  EXPECT_TRUE(waitFor([&] { return std::abs(speed()) < 1e-6 && simTime() >= t; }, 10.0) || !sim_->running());
}

TEST_F(RosMission, ReturnHomeHaltsTheMissionAndDrivesToTheDock) {
  launch({"_autostart:=true"});
  ASSERT_TRUE(waitFor([&] { return simTime() > 1005.0; }, 120.0)) << logs();
  ASSERT_TRUE(call("return_home").success);
  const int rc = node_->wait(180.0);
  const std::string summary = readFile(out() + "/summary.json");
  EXPECT_EQ(jsonField(summary, "outcome"), "returned_home") << summary << logs();
  EXPECT_EQ(rc, 0);
  EXPECT_NE(summary.find("return home requested"), std::string::npos);
  // Within a metre of the dock (1.6, 4.6).
  const size_t at = summary.find("\"pose\": [");
  ASSERT_NE(at, std::string::npos);
  double x = 0, y = 0;
  ASSERT_EQ(std::sscanf(summary.c_str() + at, "\"pose\": [%lf, %lf", &x, &y), 2);
  EXPECT_LT(std::hypot(x - 1.6, y - 4.6), 1.2) << summary;
}

// The node journals its mission; killed (SIGKILL, at a fixed moment of the
// mission through the test hook), a new node with ~resume continues it from
// the journal while the simulator (the robot) stays up: the trolley is
// collected once, the summary says where it resumed. A resume with another
// tree, or of a mission that ended, is refused with the file and line.
TEST_F(RosMission, AKilledNodeIsResumedFromItsJournalByANewOne) {
  // "_name:=" parameters stay on the parameter server that the tests share:
  // the resume's are taken off again whatever the outcome.
  struct TakeOff {
    ~TakeOff() {
      for (const char* key : {"resume", "tree", "journal_period"})
        ::ros::param::del(std::string("/trolleybot_node/") + key);
    }
  } take_off;
  ::setenv("TROLLEYBOT_KILL_AT", "12", 1);
  launch({"_autostart:=true", "_journal_period:=2"});
  ::unsetenv("TROLLEYBOT_KILL_AT");
  const int killed = node_->wait(120.0);
  ASSERT_EQ(killed, 128 + SIGKILL) << logs();
  ASSERT_TRUE(std::filesystem::exists(out() + "/journal/CURRENT")) << logs();
  EXPECT_FALSE(std::filesystem::exists(out() + "/summary.json")) << "killed: no report";
  {
    Process other({node_args_[0], "_out:=" + out(), "_resume:=true",
                   "_tree:=" + std::string(TROLLEYBOT_SOURCE_DIR) + "/trees/explore_only.xml"},
                  (dir_.path() / "other.log").string());
    EXPECT_EQ(other.wait(60.0), 2);
    EXPECT_NE(other.output().find("journal/header.txt:2"), std::string::npos) << other.output();
    ::ros::param::del("/trolleybot_node/tree");
  }
  node_ = nodeAgain({"_resume:=true"}, "resumed.log");
  const int rc = node_->wait(240.0);
  ASSERT_GE(rc, 0) << "the resumed mission did not end\n" << logs();
  const std::string summary = readFile(out() + "/summary.json");
  EXPECT_EQ(rc, 0) << summary << logs();
  EXPECT_EQ(jsonField(summary, "outcome"), "complete") << summary;
  EXPECT_EQ(jsonField(summary, "trolleys_collected"), "1") << summary;
  EXPECT_GT(std::stod(jsonField(summary, "resumed_from_s")), 5.0) << summary;
  EXPECT_LE(std::stod(jsonField(summary, "resumed_from_s")), 12.0) << summary;
  EXPECT_NE(summary.find("resumed from the journal's snapshot"), std::string::npos) << summary;
  EXPECT_TRUE(std::filesystem::exists(out() + "/journal/ENDED"));
  std::unique_ptr<Process> again = nodeAgain({"_resume:=true"}, "again.log");
  EXPECT_EQ(again->wait(60.0), 2);
  EXPECT_NE(again->output().find("has ended"), std::string::npos) << again->output();
}

}  // namespace
}  // namespace trolleybot
