#pragma once
/// The robot as every module sees it: the base's geometry and limits, where
/// the LiDAR, camera and gripper sit. One `robot:` section of params.yaml
/// fills it; the simulator simulates this robot, the planners plan for its
/// footprint, the controller drives within its limits, the world model knows
/// its sensors' mounts. Plain structs; the base frame's origin is the rear
/// axle centre, x forward.

#include <cmath>
#include <string>

#include "common/geometry.h"
#include "common/option_table.h"

namespace trolleybot {

class YamlNode;

/// Kinematic bicycle base.
struct RobotBase {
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
  /// The body's rectangle in the base frame.
  Polygon2 footprint() const;
};

struct LidarMount {
  double x = 0.3;       ///< [m] ahead of the rear axle
  double height = 1.0;  ///< [m] above the floor
};

/// The camera that confirms trolleys (paper Sec. IV-B: d_range of Eq. 6).
struct CameraModel {
  double horizontal_fov = 70.0 * M_PI / 180.0;  ///< [rad]
  double range = 5.0;                           ///< [m] d_range
  double mount_height = 0.8;                    ///< [m]
};

struct GripperModel {
  double offset = 0.95;                          ///< [m] ahead of the rear axle (the front bumper)
  double position_tolerance = 0.15;              ///< [m] gripper to handle
  double heading_tolerance = 10.0 * M_PI / 180;  ///< [rad]
  /// The load (an airport trolley) as the mission knows it: its handle is
  /// `handle_to_centre` behind its centre along its heading, and held, it
  /// reaches `load_length` ahead of the gripper, `load_width` wide.
  double handle_to_centre = 0.40;  ///< [m]
  double load_length = 0.75;       ///< [m]
  double load_width = 0.60;        ///< [m]
  double load_height = 0.95;       ///< [m]
};

struct RobotModel {
  RobotBase base;
  LidarMount lidar;
  CameraModel camera;
  GripperModel gripper;
  bool isValid(std::string* why) const;
};

/// The declaration of every robot option (robot_model.cpp).
const OptionTable<RobotBase>& robotBaseOptionTable();
const OptionTable<RobotModel>& robotOptionTable();

/// Fills a RobotModel from the `robot` section; InputError names a bad key.
RobotModel loadRobotModel(const YamlNode& section);

}  // namespace trolleybot
