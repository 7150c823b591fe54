#include "hw/sim/sim_options.h"

#include "common/yaml_node.h"

namespace trolleybot::hw::sim {

namespace {
bool explain(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}
}  // namespace

bool LidarOptions::isValid(std::string* why) const {
  if (rows < 2 || cols < 8) return explain(why, "lidar needs at least 2 rows and 8 columns");
  if (!(vertical_fov > 0 && vertical_fov < M_PI)) return explain(why, "vertical_fov must be in (0, 180) deg");
  if (!(max_range > min_range && min_range >= 0)) return explain(why, "need 0 <= min_range < max_range");
  if (range_noise < 0 || dropout < 0 || dropout >= 1) return explain(why, "noise must be >= 0 and dropout in [0, 1)");
  if (!(mount_height > 0)) return explain(why, "mount_height must be positive");
  return true;
}

bool BaseOptions::isValid(std::string* why) const {
  if (!(wheelbase > 0 && max_steer > 0 && max_steer < M_PI / 2)) return explain(why, "need wheelbase > 0 and max_steer in (0, 90) deg");
  if (!(max_speed > 0 && max_accel > 0 && max_decel > 0 && max_steer_rate > 0)) return explain(why, "speed, acceleration and steer-rate limits must be positive");
  if (!(width > 0 && front_overhang + rear_overhang > 0)) return explain(why, "footprint must have positive size");
  return true;
}

Polygon2 BaseOptions::footprint() const {
  return rectanglePolygon({-rear_overhang, -width / 2}, {front_overhang, width / 2});
}

bool CameraOptions::isValid(std::string* why) const {
  if (!(horizontal_fov > 0 && horizontal_fov < 2 * M_PI)) return explain(why, "camera horizontal_fov must be in (0, 360) deg");
  if (!(range > 0)) return explain(why, "camera range must be positive");
  if (miss_rate < 0 || miss_rate > 1) return explain(why, "camera miss_rate must be in [0, 1]");
  return true;
}

bool GripperOptions::isValid(std::string* why) const {
  if (!(position_tolerance > 0 && heading_tolerance > 0)) return explain(why, "gripper tolerances must be positive");
  return true;
}

bool SimOptions::isValid(std::string* why) const {
  if (!lidar.isValid(why) || !base.isValid(why) || !camera.isValid(why) || !gripper.isValid(why)) return false;
  if (!(lidar_rate > 0 && control_rate >= lidar_rate)) return explain(why, "need control_rate >= lidar_rate > 0");
  if (!(coverage_resolution > 0)) return explain(why, "coverage_resolution must be positive");
  return true;
}

SimOptions loadSimOptions(const YamlNode& s) {
  SimOptions o;
  s.allowOnly({"lidar", "base", "camera", "gripper", "lidar_rate", "control_rate", "coverage_resolution"});
  readDouble(s, "lidar_rate", o.lidar_rate, 0.1, 100.0);
  readDouble(s, "control_rate", o.control_rate, 0.1, 1000.0);
  readDouble(s, "coverage_resolution", o.coverage_resolution, 0.01, 2.0);
  if (auto n = s.find("lidar")) {
    n->allowOnly({"rows", "cols", "vertical_fov_deg", "max_range", "min_range", "range_noise", "dropout", "mount_x",
                  "mount_height"});
    readInt(*n, "rows", o.lidar.rows, 2, 512);
    readInt(*n, "cols", o.lidar.cols, 8, 8192);
    readDegrees(*n, "vertical_fov_deg", o.lidar.vertical_fov, 1.0, 179.0);
    readDouble(*n, "max_range", o.lidar.max_range, 0.5, 500.0);
    readDouble(*n, "min_range", o.lidar.min_range, 0.0, 10.0);
    readDouble(*n, "range_noise", o.lidar.range_noise, 0.0, 1.0);
    readDouble(*n, "dropout", o.lidar.dropout, 0.0, 0.99);
    readDouble(*n, "mount_x", o.lidar.mount_x, -5.0, 5.0);
    readDouble(*n, "mount_height", o.lidar.mount_height, 0.05, 5.0);
  }
  if (auto n = s.find("base")) {
    n->allowOnly({"wheelbase", "max_steer_deg", "max_steer_rate_deg", "max_speed", "max_reverse_speed", "max_accel",
                  "max_decel", "rear_overhang", "front_overhang", "width", "body_height"});
    readDouble(*n, "wheelbase", o.base.wheelbase, 0.05, 10.0);
    readDegrees(*n, "max_steer_deg", o.base.max_steer, 1.0, 89.0);
    readDegrees(*n, "max_steer_rate_deg", o.base.max_steer_rate, 1.0, 3600.0);
    readDouble(*n, "max_speed", o.base.max_speed, 0.01, 20.0);
    readDouble(*n, "max_reverse_speed", o.base.max_reverse_speed, 0.0, 20.0);
    readDouble(*n, "max_accel", o.base.max_accel, 0.01, 50.0);
    readDouble(*n, "max_decel", o.base.max_decel, 0.01, 50.0);
    readDouble(*n, "rear_overhang", o.base.rear_overhang, -5.0, 10.0);
    readDouble(*n, "front_overhang", o.base.front_overhang, -5.0, 10.0);
    readDouble(*n, "width", o.base.width, 0.05, 10.0);
    readDouble(*n, "body_height", o.base.body_height, 0.05, 10.0);
  }
  if (auto n = s.find("camera")) {
    n->allowOnly({"horizontal_fov_deg", "range", "mount_height", "position_noise", "heading_noise", "miss_rate"});
    readDegrees(*n, "horizontal_fov_deg", o.camera.horizontal_fov, 1.0, 359.0);
    readDouble(*n, "range", o.camera.range, 0.1, 100.0);
    readDouble(*n, "mount_height", o.camera.mount_height, 0.05, 5.0);
    readDouble(*n, "position_noise", o.camera.position_noise, 0.0, 5.0);
    readDouble(*n, "heading_noise", o.camera.heading_noise, 0.0, 3.0);
    readDouble(*n, "miss_rate", o.camera.miss_rate, 0.0, 1.0);
  }
  if (auto n = s.find("gripper")) {
    n->allowOnly({"offset", "position_tolerance", "heading_tolerance_deg"});
    readDouble(*n, "offset", o.gripper.offset, -5.0, 5.0);
    readDouble(*n, "position_tolerance", o.gripper.position_tolerance, 0.001, 5.0);
    readDegrees(*n, "heading_tolerance_deg", o.gripper.heading_tolerance, 0.1, 180.0);
  }
  std::string why;
  if (!o.isValid(&why)) s.fail(why);
  return o;
}

}  // namespace trolleybot::hw::sim
