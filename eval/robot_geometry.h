#pragma once
/// The simulated base's geometry as the planners and the controller see it
/// (until the `robot:` parameter section gives both one source).

#include "hw/sim/sim_options.h"
#include "skills/planning/vehicle.h"

namespace trolleybot::eval {

inline skills::VehicleGeometry vehicleGeometryOf(const hw::sim::BaseOptions& b) {
  skills::VehicleGeometry v;
  v.wheelbase = b.wheelbase;
  v.max_steer = b.max_steer;
  v.rear_overhang = b.rear_overhang;
  v.front_overhang = b.front_overhang;
  v.width = b.width;
  return v;
}

}  // namespace trolleybot::eval
