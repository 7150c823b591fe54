#pragma once
/// Simulated Ouster OS1-like LiDAR: an organized scan of rows x cols beams,
/// with per-point ground-truth classes in a separate channel for evaluation.

#include <cstdint>
#include <vector>

#include "common/scan.h"
#include "hw/sim/ray_caster.h"
#include "hw/sim/sim_options.h"

namespace trolleybot::hw::sim {

/// A scan plus the truth the mapper must never see.
struct SimScan {
  Scan scan;
  std::vector<PointClass> labels;  ///< per point, kNone where no return
  /// Per column: how far [m] the column's horizontal ray at the sensor's
  /// height reaches before a solid spanning that height stops it (trolleys,
  /// wire baskets, do not), at most the range; the ground-truth coverage's
  /// line of sight, from the rays the scan cast anyway.
  std::vector<float> horizontal_reach;
};

class Lidar {
 public:
  /// `mount`: where the sensor sits on the robot (robot.lidar).
  explicit Lidar(const LidarOptions& options, const LidarMount& mount = {});
  const LidarOptions& options() const { return options_; }

  /// Elevation of row r [rad]: row 0 is the top beam.
  double rowElevation(int row) const;
  /// Azimuth of column c in the sensor frame [rad], counter-clockwise from +x.
  double columnAzimuth(int col) const;

  /// Scans from the robot at `base_pose` (noise drawn from `seed`).
  SimScan scan(const RayCaster& caster, const Pose2& base_pose, double stamp, uint64_t seed) const;

  /// Sensor pose for a base pose (the LiDAR sits mount.x ahead of the rear axle).
  Pose2 sensorPose(const Pose2& base_pose) const;

 private:
  LidarOptions options_;
  LidarMount mount_;
  std::vector<double> tan_elev_, cos_elev_, sin_elev_;
  std::vector<double> cos_az_, sin_az_;
};

}  // namespace trolleybot::hw::sim
