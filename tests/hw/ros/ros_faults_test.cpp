// trolleybot_node against a robot this test plays itself at realtime pace
// (docs/ros.md "Real time, safety and bad input"): a real simulated scan and
// odometry of the two-room world published by the test, then the odometry
// cut (the robot holds, zero velocity), the e-stop, malformed messages of
// every kind (dropped and counted; the node keeps its state) and an odometry
// jump (detected). Each test has its own roscore (ros_support.h).

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <limits>
#include <mutex>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <std_msgs/Bool.h>
#include <std_msgs/String.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include "hw/ros/cloud_ingest.h"
#include "hw/ros/ros_robot.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "tests/hw/ros/ros_support.h"
#include "tests/support/temp_dir.h"

namespace trolleybot {
namespace {

using testsupport::jsonField;
using testsupport::Process;
using testsupport::waitFor;

class RosFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    hw::sim::Simulator sim(hw::sim::loadWorld(std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml"), {}, 5);
    sim.step();
    sim.step();
    scan_ = *sim.pollScan();
    body_ = sim.lidar().sensorPose(sim.pose());
    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("/ouster/points", 10);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("/Odometry", 10);
    estop_pub_ = nh_.advertise<std_msgs::Bool>("/trolleybot/estop", 2, true);
    cmd_sub_ = nh_.subscribe<geometry_msgs::Twist>("/cmd_vel", 100, [this](const geometry_msgs::TwistConstPtr& m) {
      std::lock_guard<std::mutex> l(mu_);
      ++cmds_;
      last_v_ = m->linear.x;
      if (std::abs(m->linear.x) > 1e-9) ++moving_cmds_;
    });
    status_sub_ =
        nh_.subscribe<std_msgs::String>("/trolleybot_node/status", 10, [this](const std_msgs::StringConstPtr& m) {
          std::lock_guard<std::mutex> l(mu_);
          status_ = m->data;
        });
    player_ = std::thread([this] { play(); });
    base_ = sim.pose();
    std::vector<std::string> args{
        TROLLEYBOT_NODE_BIN,    "_pace:=realtime",
        "_autostart:=true",     "_tree:=" + std::string(TROLLEYBOT_SOURCE_DIR) + "/trees/explore_only.xml",
        "_sensor_timeout:=0.5", "_cloud/max_points:=100000",
        "_progress:=0",         "_out:=" + out()};
    for (const std::string& a : extraNodeArgs()) args.push_back(a);
    node_ = std::make_unique<Process>(args, dir_.path() / "node.log");
  }
  /// The node's arguments beyond the fixture's.
  virtual std::vector<std::string> extraNodeArgs() const { return {}; }
  void TearDown() override {
    stop_ = true;
    player_.join();
  }
  /// The robot: a cloud at 10 Hz and odometry at 20 Hz, stamped now, standing still.
  void play() {
    ::ros::WallRate rate(20.0);
    long k = 0;
    while (!stop_ && ::ros::ok()) {
      const ::ros::Time now = ::ros::Time::now();
      if (odom_on_) {
        nav_msgs::Odometry o;
        o.header.stamp = now;
        o.header.frame_id = "camera_init";
        o.child_frame_id = "body";
        o.pose.pose.position.x = body_.x + jump_;
        o.pose.pose.position.y = body_.y;
        o.pose.pose.position.z = 1.0;
        o.pose.pose.orientation.z = std::sin(body_.yaw / 2);
        o.pose.pose.orientation.w = std::cos(body_.yaw / 2);
        odom_pub_.publish(o);
      }
      if (cloud_on_ && k % 2 == 0) {
        Scan s = scan_;
        s.stamp = now.toSec();
        cloud_pub_.publish(hw::ros::scanToCloud(s, hw::ros::CloudFormat::kOuster, "os_lidar"));
      }
      ++k;
      rate.sleep();
    }
  }
  std::string out() const { return (dir_.path() / "mission").string(); }
  /// The node's summary.json, once it has ended ("" when it wrote none).
  std::string summaryText() const {
    std::ifstream f(out() + "/summary.json");
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  std::string status(const std::string& key) {
    std::lock_guard<std::mutex> l(mu_);
    return jsonField(status_, key);
  }
  long cmds() {
    std::lock_guard<std::mutex> l(mu_);
    return cmds_;
  }
  double lastV() {
    std::lock_guard<std::mutex> l(mu_);
    return last_v_;
  }
  long movingCmds() {
    std::lock_guard<std::mutex> l(mu_);
    return moving_cmds_;
  }
  /// Commands sent over the next `periods` are all zero.
  void expectZeroCommands(int periods, const char* why) {
    const long c0 = cmds(), m0 = movingCmds();
    waitFor([&] { return cmds() >= c0 + periods; }, 30.0);
    EXPECT_EQ(movingCmds(), m0) << why << ": a moving command while holding";
  }

  testsupport::TempDir dir_;
  ::ros::NodeHandle nh_;
  Scan scan_;
  Pose2 body_, base_;  ///< the LiDAR's and the base's pose, standing
  ::ros::Publisher cloud_pub_, odom_pub_, estop_pub_;
  ::ros::Subscriber cmd_sub_, status_sub_;
  std::thread player_;
  std::atomic<bool> stop_{false}, odom_on_{true}, cloud_on_{true};
  std::atomic<double> jump_{0.0};
  std::unique_ptr<Process> node_;
  std::mutex mu_;
  long cmds_ = 0, moving_cmds_ = 0;
  double last_v_ = 0.0;
  std::string status_;
};

TEST_F(RosFaults, SilentSensorsAndTheEStopHoldTheRobotBadMessagesAreDropped) {
  ASSERT_TRUE(waitFor([&] { return status("state") == "running" && movingCmds() > 0; }, 60.0)) << node_->output();
  // The odometry stops: the robot holds, every command is zero, until it returns.
  odom_on_ = false;
  ASSERT_TRUE(waitFor([&] { return status("hold").find("no odometry") != std::string::npos; }, 30.0))
      << node_->output();
  EXPECT_EQ(lastV(), 0.0);
  expectZeroCommands(10, "no odometry");
  odom_on_ = true;
  ASSERT_TRUE(waitFor([&] { return status("state") == "running"; }, 30.0)) << node_->output();
  // The e-stop.
  std_msgs::Bool on;
  on.data = true;
  estop_pub_.publish(on);
  ASSERT_TRUE(waitFor([&] { return status("hold") == "e-stop pressed"; }, 30.0)) << node_->output();
  expectZeroCommands(10, "e-stop");
  std_msgs::Bool off;
  off.data = false;
  estop_pub_.publish(off);
  ASSERT_TRUE(waitFor([&] { return status("state") == "running"; }, 30.0)) << node_->output();

  // Malformed messages: each dropped and counted, the node goes on.
  const double explored = std::atof(status("explored_m2").c_str());
  EXPECT_GT(explored, 5.0);
  const long dropped0 = std::atol(status("dropped").c_str());
  std::vector<sensor_msgs::PointCloud2> bad;
  auto good = [&] {
    Scan s = scan_;
    s.stamp = ::ros::Time::now().toSec();
    return hw::ros::scanToCloud(s, hw::ros::CloudFormat::kOuster, "os_lidar");
  };
  {
    sensor_msgs::PointCloud2 c = good();  // every point NaN
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (size_t i = 0; i < c.width * c.height; ++i) std::memcpy(c.data.data() + i * c.point_step, &nan, 4);
    bad.push_back(c);
  }
  {
    sensor_msgs::PointCloud2 c = good();  // empty
    c.width = 0;
    c.data.clear();
    bad.push_back(c);
  }
  bad.push_back(good());  // larger than ~cloud/max_points (65 536 > 100 000? no: made larger below)
  {
    sensor_msgs::PointCloud2& c = bad.back();
    c.height *= 2;
    c.data.resize(static_cast<size_t>(c.row_step) * c.height);
  }
  {
    sensor_msgs::PointCloud2 c = good();  // no z
    c.fields.erase(c.fields.begin() + 2);
    bad.push_back(c);
  }
  {
    sensor_msgs::PointCloud2 c = good();  // x as float64
    c.fields[0].datatype = sensor_msgs::PointField::FLOAT64;
    bad.push_back(c);
  }
  {
    sensor_msgs::PointCloud2 c = good();  // an unknown frame
    c.header.frame_id = "velodyne";
    bad.push_back(c);
  }
  {
    sensor_msgs::PointCloud2 c = good();  // from the future
    c.header.stamp = ::ros::Time::now() + ::ros::Duration(30.0);
    bad.push_back(c);
  }
  {
    sensor_msgs::PointCloud2 c = good();  // out of order
    c.header.stamp = ::ros::Time::now() - ::ros::Duration(20.0);
    bad.push_back(c);
  }
  // Each bad cloud is sent, stamped now unless its stamp is its fault, until
  // the node has counted one more drop. The player's good clouds pause
  // meanwhile (the robot holds for want of a LiDAR frame): the node keeps
  // the newest 4 clouds (a sensor's queue), and on a loaded machine the
  // good ones pushed the bad ones out before the node read them (CI at
  // f98eecf, and each time with one busy loop beside the test).
  // One count for the whole run: a cloud sent again and counted late is not
  // credited to the next.
  cloud_on_ = false;
  const long before = std::atol(status("dropped").c_str());
  for (size_t i = 0; i < bad.size(); ++i) {
    // Stamped as it is sent: now, 30 s ahead (from the future), 20 s back (out of order).
    const double offset = i + 2 == bad.size() ? 30.0 : i + 1 == bad.size() ? -20.0 : 0.0;
    const long want = before + static_cast<long>(i) + 1;
    bool counted = false;
    for (int attempt = 0; attempt < 10 && !counted; ++attempt) {
      sensor_msgs::PointCloud2 c = bad[i];
      c.header.stamp = ::ros::Time::now() + ::ros::Duration(offset);
      cloud_pub_.publish(c);
      counted = waitFor([&] { return std::atol(status("dropped").c_str()) >= want; }, 3.0);
    }
    EXPECT_TRUE(counted) << "bad cloud " << i << " was not counted dropped\n" << node_->output();
  }
  cloud_on_ = true;
  {
    nav_msgs::Odometry o;  // a NaN pose
    o.header.stamp = ::ros::Time::now();
    o.header.frame_id = "camera_init";
    o.pose.pose.position.x = std::numeric_limits<double>::quiet_NaN();
    o.pose.pose.orientation.w = 1.0;
    odom_pub_.publish(o);
    o.header.frame_id = "odom";  // an unknown frame
    o.pose.pose.position.x = 0.0;
    odom_pub_.publish(o);
  }
  const long expected = dropped0 + static_cast<long>(bad.size()) + 2;
  ASSERT_TRUE(waitFor([&] { return std::atol(status("dropped").c_str()) >= expected; }, 30.0))
      << "dropped " << status("dropped") << ", expected at least " << expected << "\n"
      << node_->output();
  EXPECT_TRUE(node_->running());
  ASSERT_TRUE(waitFor([&] { return status("state") == "running"; }, 30.0));
  EXPECT_GE(std::atof(status("explored_m2").c_str()), explored - 1.0);  // the map is kept

  // A relocalisation: the odometry jumps 3 m. Absorbed into map -> odom: the
  // robot stays where the map has it (the scans after it land on the map).
  const double x_before = std::atof(status("x").c_str());
  EXPECT_NEAR(x_before, body_.x - 0.3, 0.05);  // base_link 0.3 m behind the LiDAR
  jump_ = 3.0;
  ASSERT_TRUE(waitFor([&] { return status("jumps") == "1"; }, 30.0)) << node_->output();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_NEAR(std::atof(status("x").c_str()), x_before, 0.2) << "the jump moved the robot on the map";
  EXPECT_TRUE(node_->running());

  EXPECT_EQ(node_->stop(10.0), 130);  // SIGINT: aborted, with its report
  const std::string summary = summaryText();
  EXPECT_EQ(jsonField(summary, "outcome"), "aborted") << summary;
  EXPECT_EQ(jsonField(summary, "odometry_jumps"), "1") << summary;
  for (const char* reason : {"malformed cloud", "unknown frame", "from the future", "out of order", "not finite"})
    EXPECT_NE(summary.find(std::string("\"") + reason + "\""), std::string::npos) << reason << "\n" << summary;
  // The hold came once the odometry had been silent for the timeout (500 ms,
  // the node's own wall clock), not before. How soon after is the machine's
  // load: 693 ms with one busy loop beside the test (650 was asserted until
  // stop 50); the bound here only catches a hold that never came in time.
  const size_t h = summary.find("holding: no odometry for ");
  ASSERT_NE(h, std::string::npos) << summary;
  const int held_after = std::atoi(summary.c_str() + h + std::strlen("holding: no odometry for "));
  EXPECT_GE(held_after, 500) << summary;
  EXPECT_LE(held_after, 3000) << summary;
}

/// The robot as above with scan matching on and the two-room world's dock.
class RosDockMarker : public RosFaults {
 protected:
  std::vector<std::string> extraNodeArgs() const override {
    return {"_world_model/localization/enabled:=true", "_dock:=[1.6, 4.6, 3.14159]"};
  }
};

// The dock's marker over ROS (docs/ros.md): a detector on a camera that
// is not at base_link publishes the dock's pose in the camera's frame; the
// bridge takes it to base_link with tf, so the localizer finds the robot
// where it stands (offset ~0). Were the camera's frame taken for
// base_link, the marker would put the robot about 1.2 m away. A marker in
// an unknown frame and one with a NaN pose are dropped with their reasons.
// Disabled from stop 49 to 51 as flaky: the node stalled (status
// "dropped" stayed 0 for 30 s; it did not stop within 10 s of SIGINT). The
// cause was the realtime pace's sleep, not the marker: a period that ended
// less than a millisecond after its deadline slept a negative duration,
// 136 years to ros_wallsleep (PacePeriod.SleepsUntilTheNextDeadline...).
TEST_F(RosDockMarker, TheMarkerIsTakenToTheBaseWithTfAndBadOnesAreDropped) {
  ASSERT_TRUE(waitFor([&] { return status("state") == "running"; }, 60.0)) << node_->output();
  // The node's pose is the base's in the simulator (the odometry starts there).
  ASSERT_NEAR(std::atof(status("x").c_str()), base_.x, 0.05) << node_->output();
  ASSERT_NEAR(std::atof(status("y").c_str()), base_.y, 0.05);
  // The camera: 0.9 m ahead of base_link, 0.6 m to the left, 1.4 m up, turned 30° left.
  const Eigen::Isometry3d camera_in_base =
      Eigen::Translation3d(0.9, 0.6, 1.4) * Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ());
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped ct;
  ct.header.stamp = ::ros::Time::now();
  ct.header.frame_id = "base_link";
  ct.child_frame_id = "dock_camera";
  const geometry_msgs::Pose cp = hw::ros::poseOf(camera_in_base);
  ct.transform.translation.x = cp.position.x;
  ct.transform.translation.y = cp.position.y;
  ct.transform.translation.z = cp.position.z;
  ct.transform.rotation = cp.orientation;
  static_tf.sendTransform(ct);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the node's listener has it
  // The dock, as the camera sees it from where the robot stands.
  const Pose2 dock{1.6, 4.6, 3.14159};
  const Pose2 dock_in_base = base_.inverse().compose(dock);
  const Eigen::Isometry3d dock3 = Eigen::Translation3d(dock_in_base.x, dock_in_base.y, 2.5) *
                                  Eigen::AngleAxisd(dock_in_base.yaw, Eigen::Vector3d::UnitZ());
  ::ros::Publisher pub = nh_.advertise<geometry_msgs::PoseStamped>("/trolleybot/dock_marker", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 30.0));
  geometry_msgs::PoseStamped m;
  m.header.frame_id = "dock_camera";
  m.pose = hw::ros::poseOf(camera_in_base.inverse() * dock3);
  const int kGood = 30;
  for (int i = 0; i < kGood; ++i) {
    m.header.stamp = ::ros::Time::now();
    pub.publish(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  // The bad ones a few times over (a loaded machine may drop one from a queue).
  for (int i = 0; i < 10; ++i) {
    geometry_msgs::PoseStamped bad = m;  // an unknown frame
    bad.header.stamp = ::ros::Time::now();
    bad.header.frame_id = "nowhere";
    pub.publish(bad);
    bad.header.frame_id = "dock_camera";  // a NaN pose
    bad.pose.position.x = std::numeric_limits<double>::quiet_NaN();
    pub.publish(bad);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_TRUE(node_->running());

  EXPECT_EQ(node_->stop(10.0), 130) << node_->output();  // SIGINT: aborted, with its report
  const std::string summary = summaryText();
  // Received and taken to base_link: the good ones (a loaded machine may drop some from the queue), none of the bad.
  EXPECT_LE(std::atol(jsonField(summary, "dock_markers").c_str()), kGood) << summary;
  EXPECT_GE(std::atol(jsonField(summary, "dock_markers").c_str()), kGood / 2) << summary;
  // The loop takes the newest sighting of a period; at 10 Hz against 20 Hz most are taken.
  EXPECT_GE(std::atol(jsonField(summary, "dock_sightings").c_str()), kGood / 3) << summary;
  EXPECT_EQ(jsonField(summary, "dock_refused"), "0") << summary;
  EXPECT_LT(std::atof(jsonField(summary, "dock_largest_offset_m").c_str()), 0.1) << summary;
  EXPECT_NE(summary.find("\"not finite\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"unknown frame\""), std::string::npos) << summary;
}

}  // namespace
}  // namespace trolleybot
