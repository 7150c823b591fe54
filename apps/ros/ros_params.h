#pragma once
/// The nodes' private ROS parameters: the parameter file's keys
/// (`~skills/safety/margin` is `skills.safety.margin`), checked by the
/// same option tables as `--set`, and the bridge's own (topics, frames,
/// pace). A wrong type or value is an InputError naming the parameter.

#include <string>
#include <vector>

#include <ros/ros.h>

#include "common/robot_model.h"
#include "hw/ros/ros_robot.h"

namespace trolleybot::apps::ros {

/// The private parameters under robot/, world_model/, skills/ and sim/ as
/// "section.key=value" overrides, in name order.
std::vector<std::string> parameterOverrides(const ::ros::NodeHandle& pnh);

std::string stringParam(const ::ros::NodeHandle& pnh, const std::string& name, const std::string& fallback);
double doubleParam(const ::ros::NodeHandle& pnh, const std::string& name, double fallback);
bool boolParam(const ::ros::NodeHandle& pnh, const std::string& name, bool fallback);
/// A list of numbers of exactly `size` entries (0: any), or `fallback` when not set.
std::vector<double> listParam(const ::ros::NodeHandle& pnh, const std::string& name,
                              const std::vector<double>& fallback, size_t size);
/// [x, y, z, roll, pitch, yaw] (m, rad) as a transform.
Eigen::Isometry3d transformParam(const ::ros::NodeHandle& pnh, const std::string& name,
                                 const Eigen::Isometry3d& fallback);

/// The bridge's options from ~topics/*, ~frames/*, ~pace and the rest; the
/// default body -> base_link puts base_link robot.lidar below and behind a
/// body at the LiDAR (FAST-LIO's body is the IMU inside an Ouster).
hw::ros::RosRobotOptions robotOptions(const ::ros::NodeHandle& pnh, const RobotModel& model);

}  // namespace trolleybot::apps::ros
