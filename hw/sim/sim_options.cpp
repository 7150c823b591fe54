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
          .require([](const O& o) { return o.min_range < o.max_range; }, "min_range must be below max_range");
  return t;
}

const OptionTable<CameraOptions>& cameraOptionTable() {
  using O = CameraOptions;
  static const auto t =
      OptionTable<O>()
          .number("position_noise", &O::position_noise, 0.0, 5.0, "m", "std-dev of the reported position")
          .number("heading_noise", &O::heading_noise, 0.0, 3.0, "rad", "std-dev of the reported heading")
          .number("miss_rate", &O::miss_rate, 0.0, 1.0, "", "probability that a visible trolley is missed")
          .number("dock_marker_height", &O::dock_marker_height, 0.0, 20.0, "m",
                  "the dock's marker stands this high over the dock (0 = no marker)")
          .number("dock_marker_range", &O::dock_marker_range, 0.0, 100.0, "m", "the camera sees the marker this far");
  return t;
}

const OptionTable<SimOptions>& simOptionTable() {
  using O = SimOptions;
  static const auto t =
      OptionTable<O>()
          .number("lidar_rate", &O::lidar_rate, 0.1, 100.0, "Hz", "")
          .number("control_rate", &O::control_rate, 0.1, 1000.0, "Hz", "")
          .number("coverage_resolution", &O::coverage_resolution, 0.01, 2.0, "m", "ground-truth coverage grid")
          .number("coverage_range", &O::coverage_range, 0.0, 1000.0, "m",
                  "floor counts as covered within this of the LiDAR (0 = as far as its rays reach)")
          .section<LidarOptions>(
              "lidar", [](O& o) -> LidarOptions& { return o.lidar; }, lidarOptionTable(), "Ouster OS1-64-like")
          .section<CameraOptions>(
              "camera", [](O& o) -> CameraOptions& { return o.camera; }, cameraOptionTable(),
              "the trolley detector's errors")
          .section<FaultOptions>(
              "faults", [](O& o) -> FaultOptions& { return o.faults; }, faultOptionTable(),
              "injected faults (docs/RELIABILITY.md), all off by default")
          .require([](const O& o) { return o.control_rate >= o.lidar_rate; },
                   "control_rate must be at least lidar_rate");
  return t;
}

bool LidarOptions::isValid(std::string* why) const { return lidarOptionTable().check(*this, why); }
bool CameraOptions::isValid(std::string* why) const { return cameraOptionTable().check(*this, why); }
bool SimOptions::isValid(std::string* why) const {
  if (!robot.isValid(why)) {
    if (why) *why = "robot." + *why;
    return false;
  }
  return simOptionTable().check(*this, why);
}

SimOptions loadSimOptions(const YamlNode& s) {
  SimOptions o;
  simOptionTable().read(s, &o);
  return o;
}

}  // namespace trolleybot::hw::sim
