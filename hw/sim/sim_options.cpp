#include "hw/sim/sim_options.h"

#include "common/yaml_node.h"

namespace trolleybot::hw::sim {

const OptionTable<LidarOptions>& lidarOptionTable() {
  using O = LidarOptions;
  static const auto t =
      OptionTable<O>()
          .integer("rows", &O::rows, 2, 512, "beams")
          .integer("cols", &O::cols, 8, 8192, "columns of one revolution")
          .degrees("vertical_fov_deg", &O::vertical_fov, 1.0, 179.0, "symmetric about the horizon")
          .number("max_range", &O::max_range, 0.5, 500.0, "m", "as in the paper's simulations")
          .number("min_range", &O::min_range, 0.0, 10.0, "m", "closer returns are dropped")
          .number("range_noise", &O::range_noise, 0.0, 1.0, "m", "std-dev of Gaussian range noise")
          .number("dropout", &O::dropout, 0.0, 0.99, "", "probability that a return is lost")
          .number("mount_x", &O::mount_x, -5.0, 5.0, "m", "ahead of the rear axle")
          .number("mount_height", &O::mount_height, 0.05, 5.0, "m", "above the floor")
          .require([](const O& o) { return o.min_range < o.max_range; }, "min_range must be below max_range");
  return t;
}

const OptionTable<BaseOptions>& baseOptionTable() {
  using O = BaseOptions;
  static const auto t = OptionTable<O>()
                            .number("wheelbase", &O::wheelbase, 0.05, 10.0, "m", "kinematic bicycle")
                            .degrees("max_steer_deg", &O::max_steer, 1.0, 89.0, "steering angle limit")
                            .degrees("max_steer_rate_deg", &O::max_steer_rate, 1.0, 3600.0, "per second")
                            .number("max_speed", &O::max_speed, 0.01, 20.0, "m/s", "paper Sec. V")
                            .number("max_reverse_speed", &O::max_reverse_speed, 0.0, 20.0, "m/s", "")
                            .number("max_accel", &O::max_accel, 0.01, 50.0, "m/s²", "")
                            .number("max_decel", &O::max_decel, 0.01, 50.0, "m/s²", "")
                            .number("rear_overhang", &O::rear_overhang, -5.0, 10.0, "m", "behind the rear axle")
                            .number("front_overhang", &O::front_overhang, -5.0, 10.0, "m", "ahead of the rear axle")
                            .number("width", &O::width, 0.05, 10.0, "m", "")
                            .number("body_height", &O::body_height, 0.05, 10.0, "m", "solids lower than this collide")
                            .require([](const O& o) { return o.front_overhang + o.rear_overhang > 0; },
                                     "the footprint must have a positive length");
  return t;
}

const OptionTable<CameraOptions>& cameraOptionTable() {
  using O = CameraOptions;
  static const auto t =
      OptionTable<O>()
          .degrees("horizontal_fov_deg", &O::horizontal_fov, 1.0, 359.0, "")
          .number("range", &O::range, 0.1, 100.0, "m", "d_range of Eq. 6")
          .number("mount_height", &O::mount_height, 0.05, 5.0, "m", "")
          .number("position_noise", &O::position_noise, 0.0, 5.0, "m", "std-dev of the reported position")
          .number("heading_noise", &O::heading_noise, 0.0, 3.0, "rad", "std-dev of the reported heading")
          .number("miss_rate", &O::miss_rate, 0.0, 1.0, "", "probability that a visible trolley is missed");
  return t;
}

const OptionTable<GripperOptions>& gripperOptionTable() {
  using O = GripperOptions;
  static const auto t = OptionTable<O>()
                            .number("offset", &O::offset, -5.0, 5.0, "m", "ahead of the rear axle")
                            .number("position_tolerance", &O::position_tolerance, 0.001, 5.0, "m", "gripper to handle")
                            .degrees("heading_tolerance_deg", &O::heading_tolerance, 0.1, 180.0, "");
  return t;
}

const OptionTable<SimOptions>& simOptionTable() {
  using O = SimOptions;
  static const auto t =
      OptionTable<O>()
          .number("lidar_rate", &O::lidar_rate, 0.1, 100.0, "Hz", "")
          .number("control_rate", &O::control_rate, 0.1, 1000.0, "Hz", "")
          .number("coverage_resolution", &O::coverage_resolution, 0.01, 2.0, "m", "ground-truth coverage grid")
          .section<LidarOptions>(
              "lidar", [](O& o) -> LidarOptions& { return o.lidar; }, lidarOptionTable(), "Ouster OS1-64-like")
          .section<BaseOptions>(
              "base", [](O& o) -> BaseOptions& { return o.base; }, baseOptionTable(), "kinematic bicycle")
          .section<CameraOptions>(
              "camera", [](O& o) -> CameraOptions& { return o.camera; }, cameraOptionTable(), "confirms trolleys")
          .section<GripperOptions>(
              "gripper", [](O& o) -> GripperOptions& { return o.gripper; }, gripperOptionTable(), "")
          .require([](const O& o) { return o.control_rate >= o.lidar_rate; },
                   "control_rate must be at least lidar_rate");
  return t;
}

bool LidarOptions::isValid(std::string* why) const { return lidarOptionTable().check(*this, why); }
bool BaseOptions::isValid(std::string* why) const { return baseOptionTable().check(*this, why); }
bool CameraOptions::isValid(std::string* why) const { return cameraOptionTable().check(*this, why); }
bool GripperOptions::isValid(std::string* why) const { return gripperOptionTable().check(*this, why); }
bool SimOptions::isValid(std::string* why) const { return simOptionTable().check(*this, why); }

Polygon2 BaseOptions::footprint() const {
  return rectanglePolygon({-rear_overhang, -width / 2}, {front_overhang, width / 2});
}

SimOptions loadSimOptions(const YamlNode& s) {
  SimOptions o;
  simOptionTable().read(s, &o);
  return o;
}

}  // namespace trolleybot::hw::sim
