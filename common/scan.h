#pragma once
/// One LiDAR sweep as the mapper receives it: an organized cloud in the sensor
/// frame plus the sensor's pose and intrinsics. Ground truth never travels here.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/geometry.h"

namespace trolleybot {

/// An organized LiDAR cloud (Ouster convention: row 0 is the highest beam,
/// column 0 looks along +x of the sensor and columns advance counter-clockwise).
struct Scan {
  int rows = 0;
  int cols = 0;
  /// rows*cols points, row-major, in the sensor frame [m]; NaN where no return.
  std::vector<Eigen::Vector3f> points;
  /// rows*cols measured ranges [m]; 0 where no return.
  std::vector<float> range;
  /// Elevation of each row's beam [rad], row 0 highest.
  std::vector<float> row_elevation;
  /// Sensor pose in the map frame (odometry): planar pose and mount height [m].
  Pose2 sensor_pose;
  double sensor_height = 0.0;
  double max_range = 0.0;  ///< [m]
  double stamp = 0.0;      ///< [s] on the mission clock

  int index(int row, int col) const { return row * cols + col; }
  bool valid(int row, int col) const { return range[index(row, col)] > 0.0f; }
};

}  // namespace trolleybot
