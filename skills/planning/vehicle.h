#pragma once
/// The robot as the planners and the controller see it: a kinematic bicycle
/// (rear-axle reference point) with a rectangular footprint, and the circles
/// that cover that footprint for clearance checks against a DistanceField.

#include <cmath>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/robot_model.h"

namespace trolleybot::skills {

struct VehicleGeometry {
  double wheelbase = 0.8;                  ///< [m]
  double max_steer = 34.4 * M_PI / 180.0;  ///< [rad]
  double rear_overhang = 0.25;             ///< [m] footprint behind the rear axle
  double front_overhang = 0.95;            ///< [m] footprint ahead of the rear axle
  double width = 0.6;                      ///< [m]
  double minTurningRadius() const { return wheelbase / std::tan(max_steer); }
  /// The footprint rectangle in the base frame (x forward from the rear axle).
  Polygon2 footprint() const { return rectanglePolygon({-rear_overhang, -width / 2}, {front_overhang, width / 2}); }
  bool isValid(std::string* why) const;
};

/// The planning geometry of the robot's base (robot.base).
VehicleGeometry vehicleGeometryOf(const RobotBase& base);

/// The length of the shortest forward-only path of a car with turning
/// radius `radius` from `from` to the point `to`, its final heading free: a
/// turn at the full radius, left or right, then a straight line to the point
/// (the CS paths of Dubins 1957; a point inside one turning circle is
/// reached round the other). At least the straight distance; a point ahead
/// costs that, one behind about π·radius more.
double forwardTurnLength(const Pose2& from, const Vec2& to, double radius);

/// Circles along the footprint's axis whose union covers the rectangle; each
/// radius is at most `inflation` × half the width.
struct CoveringCircles {
  std::vector<double> offsets;  ///< [m] along the body axis from the rear axle
  double radius = 0.0;          ///< [m]
  static CoveringCircles of(const VehicleGeometry& v, double inflation = 1.05);
};

}  // namespace trolleybot::skills
