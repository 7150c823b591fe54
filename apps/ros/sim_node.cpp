// trolleybot_sim_node: the built-in simulator behind the robot's topics
// (docs/ros.md): clouds in ouster-ros's organized layout on /ouster/points,
// FAST-LIO's /Odometry (camera_init -> body, with its tf), the camera's
// detections, the gripper's Trigger services and state, /clock. Two paces:
// realtime (simulated time follows the wall clock at ~rate_factor) and
// lockstep (one control period each time the mission has answered the last
// with a cmd_vel: deterministic, as fast as the machine allows). ~record_bag
// writes the clouds, odometry and tf to a bag.

#include <csignal>
#include <cstdio>
#include <memory>

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>
#include <std_msgs/UInt64MultiArray.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/transform_broadcaster.h>

#include "apps/params.h"
#include "apps/ros/ros_params.h"
#include "common/errors.h"
#include "hw/ros/cloud_ingest.h"
#include "hw/ros/ros_robot.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"

#ifndef TROLLEYBOT_CONFIG_DIR
#define TROLLEYBOT_CONFIG_DIR "config"
#endif

namespace trolleybot::apps::ros {
namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void onSignal(int sig) { g_signal = sig; }

Eigen::Isometry3d planar(const Pose2& p, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.x, p.y, z);
  T.linear() = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

int runSim(::ros::NodeHandle& nh, ::ros::NodeHandle& pnh) {
  const std::string params_file = stringParam(pnh, "params_file", std::string(TROLLEYBOT_CONFIG_DIR) + "/params.yaml");
  const Params p = loadParams(params_file, parameterOverrides(pnh));
  const std::string spec = stringParam(pnh, "world", "gen:office?seed=1&trolleys=4");
  const uint64_t seed = static_cast<uint64_t>(doubleParam(pnh, "seed", 1));
  const std::string pace = stringParam(pnh, "pace", "lockstep");
  if (pace != "lockstep" && pace != "realtime")
    throw InputError(pnh.getNamespace() + "/pace", "expects realtime or lockstep, got '" + pace + "'");
  const bool lockstep = pace == "lockstep";
  const double factor = doubleParam(pnh, "rate_factor", 1.0);
  if (!(factor > 0.0 && factor <= 100.0)) throw InputError(pnh.getNamespace() + "/rate_factor", "expects (0, 100]");
  const double max_time = doubleParam(pnh, "max_time", 1e9);
  const std::string bag_file = stringParam(pnh, "record_bag", "");
  const hw::ros::RosRobotOptions names = robotOptions(pnh, p.robot);  // the same topic and frame names
  const hw::ros::RosTopics& t = names.topics;
  const hw::ros::RosFrames& f = names.frames;

  hw::sim::Simulator sim(hw::sim::loadWorld(spec), p.sim, seed);
  const double dt = 1.0 / p.sim.control_rate;
  const auto nodelay = ::ros::TransportHints().tcpNoDelay();
  ::ros::Publisher cloud_pub = nh.advertise<sensor_msgs::PointCloud2>(t.cloud, 4);
  ::ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>(t.odometry, 50);
  ::ros::Publisher det_pub = nh.advertise<geometry_msgs::PoseArray>(t.detections, 10);
  ::ros::Publisher dock_pub;
  if (!t.dock_marker.empty()) dock_pub = nh.advertise<geometry_msgs::PoseStamped>(t.dock_marker, 10);
  ::ros::Publisher grip_pub = nh.advertise<std_msgs::String>(t.gripper_state, 10);
  ::ros::Publisher step_pub = nh.advertise<std_msgs::UInt64MultiArray>(t.lockstep, 100);
  ::ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  // The measured steering angle, as an Ackermann base's joint states give it.
  ::ros::Publisher joint_pub =
      nh.advertise<sensor_msgs::JointState>(t.joint_states.empty() ? "/joint_states" : t.joint_states, 10);
  tf2_ros::TransformBroadcaster tf;
  std::unique_ptr<rosbag::Bag> bag;
  if (!bag_file.empty()) {
    bag = std::make_unique<rosbag::Bag>();
    bag->open(bag_file, rosbag::bagmode::Write);
  }
  uint64_t cmds = 0;
  geometry_msgs::Twist cmd;
  double steer = 0.0;
  const ::ros::Subscriber cmd_sub = nh.subscribe<geometry_msgs::Twist>(
      t.cmd_vel, 100,
      [&](const geometry_msgs::TwistConstPtr& m) {
        ++cmds;
        cmd = *m;
      },
      ::ros::VoidConstPtr(), nodelay);
  auto trigger = [&](bool grasp) {
    return [&sim, grasp](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
      if (grasp) {
        const hw::GraspResult r = sim.grasp();
        res.success = r.success;
        res.message = r.reason;
      } else {
        res.success = sim.release();
        res.message = res.success ? "" : "nothing is held";
      }
      return true;
    };
  };
  const auto grasp_srv =
      nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(t.grasp_service, trigger(true));
  const auto release_srv =
      nh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(t.release_service, trigger(false));
  ROS_INFO("trolleybot_sim_node: %s, seed %llu, %s pace%s", spec.c_str(), static_cast<unsigned long long>(seed),
           pace.c_str(), bag ? (", recording " + bag_file).c_str() : "");

  // Simulated time 0 is 1000 s of ROS time in lockstep (ros::Time 0 means "unset").
  constexpr double kEpoch = 1000.0;
  uint64_t period = 0, cloud_ns = 0;
  double next_wall = ::ros::WallTime::now().toSec();
  const double mount_z = p.robot.lidar.height;
  while (::ros::ok() && !g_signal && sim.clock().now() < max_time) {
    const double now = sim.clock().now();
    // Lockstep: simulated time (also on /clock); realtime: the wall clock's
    // ROS time, as a robot's drivers stamp.
    const ::ros::Time stamp = lockstep ? ::ros::Time(kEpoch + now) : ::ros::Time::now();
    if (lockstep) {  // simulated time for nodes with use_sim_time (realtime: the wall clock is the time)
      rosgraph_msgs::Clock clk;
      clk.clock = stamp;
      clock_pub.publish(clk);
    }
    // FAST-LIO's frames: camera_init (here the world frame) -> body (at the LiDAR).
    const Eigen::Isometry3d body = planar(sim.lidar().sensorPose(sim.pose()), mount_z);
    if (std::optional<Scan> scan = sim.pollScan()) {
      scan->stamp = lockstep ? kEpoch + scan->stamp : stamp.toSec();
      sensor_msgs::PointCloud2 c = hw::ros::scanToCloud(*scan, hw::ros::CloudFormat::kOuster, f.lidar);
      cloud_pub.publish(c);
      if (bag) bag->write(t.cloud, c.header.stamp, c);
      cloud_ns = c.header.stamp.toNSec();
    }
    nav_msgs::Odometry o;
    o.header.stamp = stamp;
    o.header.frame_id = f.odom;
    o.child_frame_id = f.body;
    o.pose.pose = hw::ros::poseOf(body);
    o.twist.twist.linear.x = sim.speed();
    o.twist.twist.angular.z = sim.speed() * std::tan(sim.steeringAngle()) / p.robot.base.wheelbase;
    odom_pub.publish(o);
    geometry_msgs::TransformStamped tr;
    tr.header = o.header;
    tr.child_frame_id = f.body;
    tr.transform.translation.x = o.pose.pose.position.x;
    tr.transform.translation.y = o.pose.pose.position.y;
    tr.transform.translation.z = o.pose.pose.position.z;
    tr.transform.rotation = o.pose.pose.orientation;
    tf.sendTransform(tr);
    if (bag) {
      bag->write(t.odometry, stamp, o);
      tf2_msgs::TFMessage tm;
      tm.transforms.push_back(tr);
      bag->write("/tf", stamp, tm);
    }
    geometry_msgs::PoseArray d;
    d.header.stamp = stamp;
    d.header.frame_id = f.odom;  // the world frame: transformed by the mission with tf
    for (const hw::TrolleyDetection& det : sim.detections()) d.poses.push_back(hw::ros::poseOf(planar(det.pose, 0.0)));
    det_pub.publish(d);
    // The dock's marker, when the camera sees it, in base_link (not waited
    // for by the lockstep: a sighting is used only with matching on).
    if (dock_pub)
      if (const std::optional<hw::DockSighting> ds = sim.dockSighting()) {
        geometry_msgs::PoseStamped m;
        m.header.stamp = stamp;
        m.header.frame_id = f.base;
        m.pose = hw::ros::poseOf(planar(ds->dock_in_base, 0.0));
        dock_pub.publish(m);
      }
    sensor_msgs::JointState js;
    js.header.stamp = stamp;
    js.name = {t.steering_joint};
    js.position = {sim.steeringAngle()};
    joint_pub.publish(js);
    std_msgs::String g;
    g.data = sim.holdingTrolley() ? "holding" : "empty";
    grip_pub.publish(g);
    const uint64_t answered = cmds;
    if (lockstep) {
      std_msgs::UInt64MultiArray s;
      // The period, its stamp and the stamps of the newest cloud, odometry and detections (ns).
      s.data = {period, stamp.toNSec(), cloud_ns, stamp.toNSec(), stamp.toNSec()};
      step_pub.publish(s);
      // The mission's answer to this period (its cmd_vel); the gripper services are served meanwhile.
      while (::ros::ok() && !g_signal && cmds <= answered)
        ::ros::getGlobalCallbackQueue()->callAvailable(::ros::WallDuration(0.002));
    } else {
      next_wall += dt / factor;
      const double wall = ::ros::WallTime::now().toSec();
      if (next_wall > wall) ::ros::WallDuration(next_wall - wall).sleep();
      ::ros::getGlobalCallbackQueue()->callAvailable();
    }
    // cmd_vel: linear.x the speed, angular.z the yaw rate v tan(steer) / L (or the angle itself).
    const double v = cmd.linear.x;
    if (names.cmd_angle_instead_rotvel)
      steer = cmd.angular.z;
    else if (std::abs(v) > 1e-3)
      steer = std::atan(p.robot.base.wheelbase * cmd.angular.z / v);
    sim.command({v, steer});
    sim.step();
    ++period;
  }
  if (bag) bag->close();
  ROS_INFO("trolleybot_sim_node: stopped at t=%.1f s after %llu periods (%d trolleys collected)", sim.clock().now(),
           static_cast<unsigned long long>(period), sim.collectedCount());
  return 0;
}

}  // namespace
}  // namespace trolleybot::apps::ros

int main(int argc, char** argv) {
  ::ros::init(argc, argv, "trolleybot_sim_node", ::ros::init_options::NoSigintHandler);
  std::signal(SIGINT, trolleybot::apps::ros::onSignal);
  std::signal(SIGTERM, trolleybot::apps::ros::onSignal);
  ::ros::NodeHandle nh, pnh("~");
  int rc = 1;
  try {
    rc = trolleybot::apps::ros::runSim(nh, pnh);
  } catch (const std::exception& e) {
    ROS_FATAL("trolleybot_sim_node: %s", e.what());
    std::fprintf(stderr, "trolleybot_sim_node: %s\n", e.what());
    rc = 2;
  }
  ::ros::shutdown();
  return rc;
}
