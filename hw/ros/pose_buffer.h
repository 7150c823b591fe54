#pragma once
/// Odometry poses by stamp: interpolated at any time within what was
/// received (a cloud is mapped with the pose at its stamp and de-skewed with
/// the poses over its sweep, not with the newest pose), with jumps —
/// a relocalisation, a restarted odometry — detected and never interpolated
/// across. A jump is absorbed (REP 105: odometry is continuous, corrections
/// belong in map -> odom): the poses after it are expressed in the frame
/// that continues the poses before it, through `correction()`, so that the
/// map built so far stays consistent with the scans that follow.

#include <Eigen/Geometry>
#include <deque>
#include <optional>
#include <string>

namespace trolleybot::hw::ros {

struct PoseBufferOptions {
  double history = 5.0;  ///< [s] poses older than this behind the newest are dropped
  /// A step between two poses is a jump when it moves farther than
  /// max_speed · dt + jump_distance, or turns more than max_yaw_rate · dt + jump_angle.
  double max_speed = 3.0;      ///< [m/s]
  double jump_distance = 0.3;  ///< [m]
  double max_yaw_rate = 3.0;   ///< [rad/s]
  double jump_angle = 0.5;     ///< [rad]
  /// [s] how far past the newest pose a query may extrapolate at constant
  /// velocity (a sweep's last columns arrive before the odometry of its end).
  double max_extrapolation = 0.06;
  bool absorb_jumps = true;  ///< false: poses are kept as received (a jump moves the robot on the map)
};

class PoseBuffer {
 public:
  explicit PoseBuffer(const PoseBufferOptions& options = {}) : options_(options) {}

  enum class Added { kOk, kJump, kOutOfOrder, kNotFinite };
  /// Adds the odometry's pose at `t`. kOutOfOrder (not newer than the
  /// newest) and kNotFinite are refused; kJump is kept (absorbed: stored as
  /// the pose before it, the correction updated) and starts a new segment:
  /// no query interpolates across it.
  Added add(double t, const Eigen::Isometry3d& pose);
  /// The pose at t, interpolated (slerp) between its neighbours of one
  /// segment; nullopt before the first pose, across a jump, or more than
  /// max_extrapolation past the newest.
  std::optional<Eigen::Isometry3d> at(double t) const;
  bool empty() const { return poses_.empty(); }
  double newestTime() const { return poses_.empty() ? -1e300 : poses_.back().t; }
  const Eigen::Isometry3d& newest() const { return poses_.back().pose; }
  /// The time of the newest jump (-inf: none).
  double lastJump() const { return last_jump_; }
  int jumps() const { return jumps_; }
  /// What the last kJump moved, in words.
  const std::string& lastJumpText() const { return jump_text_; }
  /// The continuous frame's pose of the odometry's frame: identity until a
  /// jump is absorbed (stored poses = correction() * received poses).
  const Eigen::Isometry3d& correction() const { return correction_; }
  void clear() { poses_.clear(); }

 private:
  struct Stamped {
    double t;
    Eigen::Isometry3d pose;
    int segment;
  };
  PoseBufferOptions options_;
  std::deque<Stamped> poses_;
  int segment_ = 0, jumps_ = 0;
  double last_jump_ = -1e300;
  std::string jump_text_;
  Eigen::Isometry3d correction_ = Eigen::Isometry3d::Identity();
};

/// Interpolates between two poses: translation linearly, rotation by slerp.
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s);

}  // namespace trolleybot::hw::ros
