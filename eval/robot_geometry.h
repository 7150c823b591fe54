#pragma once
/// The simulated base's geometry as the planners and the controller see it
/// (until the `robot:` parameter section gives both one source).

#include "hw/sim/sim_options.h"
#include "skills/control/nmpc.h"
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

/// The NMPC's defaults with the simulated base's speed, acceleration and
/// steering-rate limits.
inline skills::NmpcOptions nmpcOptionsOf(const hw::sim::BaseOptions& b) {
  skills::NmpcOptions o;
  o.max_speed = b.max_speed;
  o.max_reverse_speed = b.max_reverse_speed;
  o.max_accel = b.max_accel;
  o.max_decel = b.max_decel;
  o.max_steer_rate = b.max_steer_rate;
  return o;
}

}  // namespace trolleybot::eval
