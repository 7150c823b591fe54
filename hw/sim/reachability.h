#pragma once
/// Where a car-like base can drive on a world's floor: a flood of the
/// (x, y, heading) lattice from one pose with the bicycle model's arcs (full
/// lock left, straight, full lock right; forward and in reverse), every pose
/// along each arc checked with the circles that cover a rectangle of the base
/// frame against the floor raster. A disc of the base's half width (what the
/// floor raster's clearance mask gives) passes a 0.8 m door into a 1 m strip
/// that a 1.2 m long body with a 1.17 m turning radius cannot turn into; this
/// answers whether the body itself can get there. Used by the world builders
/// to keep trolleys where the robot can fetch them.

#include <cmath>
#include <cstdint>
#include <vector>

#include "common/geometry.h"
#include "common/robot_model.h"
#include "hw/sim/floor_grid.h"

namespace trolleybot::hw::sim {

/// A rectangle in the base frame (x forward from the rear axle, y left).
struct BaseRectangle {
  double rear = 0.25;   ///< [m] behind the rear axle
  double front = 0.95;  ///< [m] ahead of the rear axle
  double width = 0.6;   ///< [m]
};

/// The base's body rectangle and its turning radius at full lock.
inline BaseRectangle bodyRectangle(const RobotBase& b) { return {b.rear_overhang, b.front_overhang, b.width}; }
inline double turningRadius(const RobotBase& b) { return b.wheelbase / std::tan(b.max_steer); }

struct CarReachOptions {
  double cell = 0.2;     ///< [m] the lattice's cell
  int headings = 24;     ///< heading bins; an arc turns by one bin
  double margin = 0.03;  ///< [m] kept between the covering circles and anything solid (the safety check's)
};

class CarReachability {
 public:
  /// Floods from the poses `from` (taken as reached even when their own
  /// circles touch something: a start beside a chair). `turning_radius` > 0.
  CarReachability(const FloorGrid& floor, const BaseRectangle& body, double turning_radius,
                  const std::vector<Pose2>& from, const CarReachOptions& options = {});

  /// Whether a pose within `heading_tolerance` [rad] of `pose`'s heading was
  /// reached in `pose`'s lattice cell or one of its eight neighbours.
  bool reached(const Pose2& pose, double heading_tolerance) const;
  /// Lattice states reached.
  size_t states() const { return states_; }
  /// Whether the body fits at `pose` (circles and margin).
  bool fits(const Pose2& pose) const;
  /// The floor raster's free cells within `within` [m], through free floor
  /// (not through a wall), of a lattice cell reached at any heading (1 on
  /// them, 0 elsewhere).
  std::vector<uint8_t> floorNear(double within) const;

 private:
  size_t key(int ix, int iy, int ih) const { return (static_cast<size_t>(iy) * nx_ + ix) * headings_ + ih; }
  int headingBin(double yaw) const;
  bool fits(double x, double y, double cos_yaw, double sin_yaw) const;
  /// [m] to the nearest solid from a point (bilinear in the field; -1 off the raster).
  double clearance(const Vec2& p) const;

  const FloorGrid& floor_;
  std::vector<float> distance_;  ///< [m] from each floor cell's centre to the nearest solid cell's edge
  std::vector<double> offsets_;  ///< circle centres along the body axis
  double radius_ = 0.0;
  double centre_offset_ = 0.0;    ///< the rectangle's centre along the axis
  double bounding_radius_ = 0.0;  ///< its half diagonal
  double margin_ = 0.0;
  double cell_ = 0.2;
  Vec2 origin_;
  int nx_ = 0, ny_ = 0, headings_ = 24;
  std::vector<uint8_t> visited_;
  size_t states_ = 0;
};

/// The floor the car-like base can drive to: free cells of the world's floor
/// raster `grid` within `within` [m] through free floor (about a body length) of a rear-axle
/// position reached from the start with the base's body (trolleys do not
/// count, they move). The denominator of `coverage_drivable`: a room behind a
/// door the body cannot pass is not part of it.
std::vector<uint8_t> drivableFloor(const FloorGrid& grid, const World& world, const RobotBase& base,
                                   double within = 1.0);

}  // namespace trolleybot::hw::sim
