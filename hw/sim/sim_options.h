#pragma once
/// Options of the built-in simulator: sensors, base, gripper, rates. Plain
/// structs with defaults; filled from the `sim` section of params.yaml.

#include <cmath>
#include <string>

#include "common/geometry.h"
#include "common/option_table.h"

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
  double mount_x = 0.3;            ///< [m] ahead of the rear axle
  double mount_height = 1.0;       ///< [m] above the floor
  bool isValid(std::string* why) const;
};

/// Kinematic bicycle base; the origin of the base frame is the rear axle centre.
struct BaseOptions {
  double wheelbase = 0.8;                       ///< [m]
  double max_steer = 34.4 * M_PI / 180.0;       ///< [rad]
  double max_steer_rate = 86.0 * M_PI / 180.0;  ///< [rad/s]
  double max_speed = 1.5;                       ///< [m/s] (paper Sec. V)
  double max_reverse_speed = 0.5;               ///< [m/s]
  double max_accel = 1.0;                       ///< [m/s²]
  double max_decel = 2.0;                       ///< [m/s²]
  double rear_overhang = 0.25;                  ///< [m] behind the rear axle
  double front_overhang = 0.95;                 ///< [m] ahead of the rear axle
  double width = 0.6;                           ///< [m]
  double body_height = 1.0;                     ///< [m] solids below this height collide (the LiDAR sits on top)
  bool isValid(std::string* why) const;
  /// Footprint rectangle in the base frame.
  Polygon2 footprint() const;
};

/// Front camera that confirms trolleys.
struct CameraOptions {
  double horizontal_fov = 70.0 * M_PI / 180.0;  ///< [rad]
  double range = 5.0;                           ///< [m] d_range of paper Eq. 6
  double mount_height = 0.8;                    ///< [m]
  double position_noise = 0.03;                 ///< [m] std-dev of the reported position
  double heading_noise = 0.03;                  ///< [rad] std-dev of the reported heading
  double miss_rate = 0.0;                       ///< probability that a visible trolley is missed
  bool isValid(std::string* why) const;
};

/// Gripper at the front of the base.
struct GripperOptions {
  double offset = 0.95;                          ///< [m] ahead of the rear axle (the front bumper)
  double position_tolerance = 0.15;              ///< [m] gripper to handle
  double heading_tolerance = 10.0 * M_PI / 180;  ///< [rad]
  bool isValid(std::string* why) const;
};

struct SimOptions {
  LidarOptions lidar;
  BaseOptions base;
  CameraOptions camera;
  GripperOptions gripper;
  double lidar_rate = 10.0;          ///< [Hz]
  double control_rate = 20.0;        ///< [Hz]
  double coverage_resolution = 0.1;  ///< [m] of the ground-truth coverage grid
  bool isValid(std::string* why) const;
};

/// The declaration of every simulator option (sim_options.cpp).
const OptionTable<SimOptions>& simOptionTable();

/// Fills SimOptions from the `sim` section; InputError names a bad key.
SimOptions loadSimOptions(const YamlNode& section);

}  // namespace trolleybot::hw::sim
