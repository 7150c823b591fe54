#pragma once
/// Options of the built-in simulator: the sensors' errors, rates, and the
/// robot it simulates. Plain structs with defaults; filled from the `sim`
/// section of params.yaml (and the robot from the `robot` section).

#include <cmath>
#include <string>

#include "common/geometry.h"
#include "common/option_table.h"
#include "common/robot_model.h"
#include "hw/sim/faults.h"

namespace trolleybot::hw::sim {

/// Ouster OS1-like spinning LiDAR.
struct LidarOptions {
  int rows = 64;
  int cols = 1024;
  double vertical_fov = M_PI / 2;  ///< [rad] symmetric about the horizon (±45°)
  double max_range = 10.0;         ///< [m] as in the paper's simulations
  double min_range = 0.3;          ///< [m] returns closer than this are dropped
  double range_noise = 0.01;       ///< [m] std-dev of Gaussian range noise
  double dropout = 0.0;            ///< probability that a return is lost
  bool isValid(std::string* why) const;
};

/// The simulated robot's base (the `robot.base` section).
using BaseOptions = RobotBase;

struct CameraOptions {
  double position_noise = 0.03;  ///< [m] std-dev of the reported position
  double heading_noise = 0.03;   ///< [rad] std-dev of the reported heading
  double miss_rate = 0.0;        ///< probability that a visible trolley is missed
  /// The dock's marker (hw::DockSighting): a fiducial this high over the
  /// dock's pose (0: none), seen within dock_marker_range and the camera's
  /// field of view when nothing but a held trolley's open basket stands in
  /// the line of sight, with the position and heading noise above.
  double dock_marker_height = 2.5;  ///< [m]
  double dock_marker_range = 6.0;   ///< [m]
  bool isValid(std::string* why) const;
};

struct SimOptions {
  /// The robot being simulated: its geometry, limits and mounts. Not part
  /// of the `sim` section: the apps set it from the `robot` section.
  RobotModel robot;
  LidarOptions lidar;                ///< the sensor's own properties (the mount is robot.lidar)
  CameraOptions camera;              ///< the detector's errors (the camera's geometry is robot.camera)
  FaultOptions faults;               ///< injected faults, all off by default (hw/sim/faults.h)
  double lidar_rate = 10.0;          ///< [Hz]
  double control_rate = 20.0;        ///< [Hz]
  double coverage_resolution = 0.1;  ///< [m] of the ground-truth coverage grid
  /// [m] floor counts as covered within this of the LiDAR (0: as far as
  /// its rays reach). `eval layout` sets it to the world model's
  /// occupancy.near_range when frontiers.near_only: the sweep then covers
  /// the floor as the mission's frontiers count it seen.
  double coverage_range = 0.0;
  bool isValid(std::string* why) const;
};

/// The declaration of every simulator option (sim_options.cpp).
const OptionTable<SimOptions>& simOptionTable();

/// Fills SimOptions from the `sim` section; InputError names a bad key.
SimOptions loadSimOptions(const YamlNode& section);

}  // namespace trolleybot::hw::sim
