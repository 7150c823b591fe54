#pragma once
/// Fault injection for the built-in simulator (`sim.faults`): what goes wrong
/// on a robot that runs for hours — odometry that drifts like a LiDAR-inertial
/// odometry's and jumps when it relocalises, LiDAR frames lost in bursts or
/// repeated by a frozen driver, a camera that sees trolleys that are not
/// there, a gripper that misses, a trolley that slips out on the way. All off
/// by default. Each fault draws from its own random stream, seeded from the
/// mission seed: a faulty mission is as reproducible as a clean one, and
/// switching a fault on changes none of the other streams (range noise,
/// dropout, the camera's noise, the other faults).

#include <string>

#include "common/archive.h"
#include "common/geometry.h"
#include "common/option_table.h"

namespace trolleybot::hw::sim {

struct FaultOptions {
  /// Odometry: the translation it reports is off by this fraction of the
  /// distance driven (a scale error: 0.01 = 1 cm per metre).
  double odometry_drift = 0.0;
  /// [deg/min] the heading it reports turns away from the truth this fast
  /// while the base moves.
  double yaw_drift = 0.0;
  /// [s] the odometry jumps once at this simulated time (a relocalisation);
  /// negative = never.
  double jump_time = -1.0;
  double jump_distance = 0.5;  ///< [m] the jump's length, in a random direction
  double jump_yaw = 5.0;       ///< [deg] and its turn, of a random sign
  /// [s] LiDAR frames are lost in bursts, starting on average this often
  /// (exponential gaps); 0 = never.
  double lidar_burst_interval = 0.0;
  double lidar_burst_min = 0.5;  ///< [s] a burst lasts between this
  double lidar_burst_max = 2.0;  ///< [s] and this (uniform)
  /// Probability that a frame is the previous one again (a frozen driver:
  /// the same points with a new stamp).
  double lidar_frozen_rate = 0.0;
  /// Probability per camera frame of a trolley reported where there is none
  /// (in the camera's view, on the floor in front of it).
  double camera_false_positive = 0.0;
  /// Probability that a grasp that would have held fails.
  double grasp_failure = 0.0;
  /// [s] a held trolley slips out after this long on average (exponential);
  /// 0 = never. It stays where it slipped, on the floor.
  double slip_interval = 0.0;
  /// People walking through the building (LiDAR-visible cylinders, 0.25 m
  /// radius, 1.75 m tall) from one random reachable place to the next, the
  /// corridors' and halls' floor preferred where the world names them; they
  /// wait for the robot rather than walk into it.
  int people = 0;
  double people_speed_min = 1.0;  ///< [m/s] each walks at a speed drawn between this
  double people_speed_max = 1.5;  ///< [m/s] and this
  /// [s] one door closes at this simulated time (negative = never): one of
  /// the world's doorways (World::doors) that leaves the robot a way to the
  /// dock, at least 3 m from it, preferring one that cuts a part of the
  /// building off.
  double door_close_time = -1.0;
  /// Trolleys moved by someone after the camera first saw them: each moves
  /// `move_delay` after it was first seen, once the robot is 3 m away, to
  /// open floor 3–12 m from where it stood (not within 2.5 m of the dock's
  /// radius).
  int trolleys_moved = 0;
  double move_delay = 30.0;  ///< [s]
  bool isValid(std::string* why) const;
  /// Whether any fault is on.
  bool any() const;
};

const OptionTable<FaultOptions>& faultOptionTable();

/// The odometry's error: a transform from the true map frame to the frame
/// the drifting odometry reports in, grown step by step from the true motion.
class OdometryDrift {
 public:
  /// The true motion of one step, from `before` to `after`, over `dt`:
  /// the odometry reports it scaled by 1 + odometry_drift and turned by
  /// yaw_drift · dt when the base moved.
  void advance(const FaultOptions& o, const Pose2& before, const Pose2& after, double dt);
  /// Applies a jump of `distance` towards `angle` and a turn of `yaw`.
  void jump(const Pose2& truth, double distance, double angle, double yaw);
  /// The odometry starts again at identity where the base is now (a
  /// restarted LiDAR odometry): reported(truth) is the origin.
  void restart(const Pose2& truth);
  /// The reported pose of a true one.
  Pose2 reported(const Pose2& truth) const { return error_.compose(truth); }
  /// The error transform (identity without drift).
  const Pose2& error() const { return error_; }
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  Pose2 odom_{0.0, 0.0, 0.0};  ///< the reported pose (valid once started)
  bool started_ = false;
  Pose2 error_{0.0, 0.0, 0.0};
};

}  // namespace trolleybot::hw::sim
