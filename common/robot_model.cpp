#include "common/robot_model.h"

#include "common/yaml_node.h"

namespace trolleybot {

const OptionTable<RobotBase>& robotBaseOptionTable() {
  using O = RobotBase;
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

namespace {

const OptionTable<LidarMount>& lidarMountTable() {
  using O = LidarMount;
  static const auto t = OptionTable<O>()
                            .number("mount_x", &O::x, -5.0, 5.0, "m", "ahead of the rear axle")
                            .number("mount_height", &O::height, 0.05, 5.0, "m", "above the floor");
  return t;
}

const OptionTable<CameraModel>& cameraTable() {
  using O = CameraModel;
  static const auto t = OptionTable<O>()
                            .degrees("horizontal_fov_deg", &O::horizontal_fov, 1.0, 359.0, "")
                            .number("range", &O::range, 0.1, 100.0, "m", "d_range of Eq. 6")
                            .number("mount_height", &O::mount_height, 0.05, 5.0, "m", "");
  return t;
}

const OptionTable<GripperModel>& gripperTable() {
  using O = GripperModel;
  static const auto t =
      OptionTable<O>()
          .number("offset", &O::offset, -5.0, 5.0, "m", "ahead of the rear axle")
          .number("position_tolerance", &O::position_tolerance, 0.001, 5.0, "m", "gripper to handle")
          .degrees("heading_tolerance_deg", &O::heading_tolerance, 0.1, 180.0, "")
          .number("handle_to_centre", &O::handle_to_centre, 0.0, 5.0, "m", "a trolley's handle behind its centre")
          .number("load_length", &O::load_length, 0.0, 5.0, "m", "a held trolley reaches this far ahead of the gripper")
          .number("load_width", &O::load_width, 0.0, 5.0, "m", "a held trolley's width")
          .number("load_height", &O::load_height, 0.0, 5.0, "m", "a held trolley's height");
  return t;
}

}  // namespace

const OptionTable<RobotModel>& robotOptionTable() {
  using O = RobotModel;
  static const auto t =
      OptionTable<O>()
          .section<RobotBase>(
              "base", [](O& o) -> RobotBase& { return o.base; }, robotBaseOptionTable(), "kinematic bicycle")
          .section<LidarMount>(
              "lidar", [](O& o) -> LidarMount& { return o.lidar; }, lidarMountTable(), "where the LiDAR sits")
          .section<CameraModel>(
              "camera", [](O& o) -> CameraModel& { return o.camera; }, cameraTable(), "confirms trolleys")
          .section<GripperModel>(
              "gripper", [](O& o) -> GripperModel& { return o.gripper; }, gripperTable(), "");
  return t;
}

bool RobotBase::isValid(std::string* why) const { return robotBaseOptionTable().check(*this, why); }
bool RobotModel::isValid(std::string* why) const { return robotOptionTable().check(*this, why); }

Polygon2 RobotBase::footprint() const {
  return rectanglePolygon({-rear_overhang, -width / 2}, {front_overhang, width / 2});
}

RobotModel loadRobotModel(const YamlNode& section) {
  RobotModel r;
  robotOptionTable().read(section, &r);
  return r;
}

}  // namespace trolleybot
