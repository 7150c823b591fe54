#pragma once
/// Follows a planned path with the NMPC: projects the vehicle onto the path,
/// builds the time-parametrised reference of the next N steps from a speed
/// profile (slower in curves, stopping at every change of direction and at
/// the goal), and returns the controller's command with the progress. It
/// only computes commands: the caller (the executive) applies them, so the
/// same follower drives the simulator and a real robot.

#include <string>
#include <vector>

#include "skills/control/nmpc.h"
#include "skills/planning/hybrid_astar.h"

namespace trolleybot::skills {

struct PathFollowerOptions {
  double max_lateral_accel = 0.5;        ///< [m/s²] curve speed: v <= sqrt(a_lat / |κ|)
  double stop_decel = 0.8;               ///< [m/s²] the profile's braking towards a stop and every slower part
  double steer_rate_fraction = 0.6;      ///< the profile turns the wheel at most this share of its rate limit
  double min_turn_speed = 0.3;           ///< [m/s] ... but never slows below this for it
  double start_accel = 0.5;              ///< [m/s²] the profile's start from rest
  double goal_position_tolerance = 0.2;  ///< [m]
  double goal_heading_tolerance = 0.1;   ///< [rad]
  double cusp_tolerance = 0.15;          ///< [m] a change of direction counts as reached within this
  double max_cross_track = 0.5;          ///< [m] farther from the path is kOffPath (re-plan)
  /// Near obstacles the profile slows down: with the body's clearance c at a
  /// path point (given with the path), v <= slow + (v_max - slow)·min(1, c / full),
  /// so that a door or a gap between chairs is passed at a speed whose braking
  /// distance the safety check allows, and the open floor at full speed.
  double clearance_slow_speed = 0.3;  ///< [m/s] at zero clearance
  double clearance_full_speed = 0.5;  ///< [m] clearance from which the limit is v_max
  /// The NMPC is solved every this many updates and its command held in
  /// between (the projection, goal and stall checks still run every update):
  /// 2 at a 10 Hz control rate with the NMPC's dt = 0.2 s solves once per
  /// step of its own model, which holds each input for dt (the fast profile).
  int solve_every = 1;
  bool isValid(std::string* why) const;
};

struct FollowResult {
  /// kOffPath and kStalled (stopped without progress for 3 s, or 1 s at the
  /// end outside the tolerances) ask the caller to re-plan.
  enum class Status { kFollowing, kReached, kOffPath, kStalled, kControllerFailed };
  Status status = Status::kFollowing;
  ControlCommand command;    ///< always finite; a stop when reached, a brake on a failure
  double progress = 0.0;     ///< [m] along the path
  double remaining = 0.0;    ///< [m] to the goal
  double cross_track = 0.0;  ///< [m] distance from the path
  NmpcResult::Status controller = NmpcResult::Status::kSolved;
  std::string reason;
};
const char* toString(FollowResult::Status s);

class PathFollower {
 public:
  PathFollower(const VehicleGeometry& vehicle, const NmpcOptions& nmpc = {}, const PathFollowerOptions& options = {});
  /// A new path (a re-plan); the controller's warm start is dropped.
  /// `clearance`, when given, holds the body's clearance [m] at each path
  /// point (HybridAStar::bodyClearance) for the clearance speed limit; empty
  /// or of another size means none.
  void setPath(const std::vector<PathPose>& path, const std::vector<double>& clearance = {});
  /// One control period at the vehicle's measured state.
  FollowResult update(const VehicleState& state);

 private:
  /// update() without the stall accounting.
  FollowResult step(const VehicleState& state);
  /// Arc length, curvature and the profile's speed at each path point.
  void computeProfile();
  /// The path's pose at arc length s (interpolated).
  Pose2 poseAt(double s) const;

  VehicleGeometry vehicle_;
  PathFollowerOptions options_;
  Nmpc nmpc_;
  std::vector<PathPose> path_;
  std::vector<double> s_, speed_, steer_;  ///< per path point: arc length, profile speed, wheel angle
  std::vector<double> clearance_;          ///< per path point: the body's clearance [m], or empty
  std::vector<size_t> segment_end_;        ///< index of the last point of each direction segment
  size_t segment_ = 0;                     ///< the segment being driven
  size_t nearest_ = 0;                     ///< last projection (searched forward from here)
  int stalled_ = 0;                        ///< updates stopped without progress
  double stall_progress_ = -1.0;           ///< [m] the progress when the vehicle stopped
  bool wheel_set_ = false;                 ///< the wheel was turned to the segment's start angle
  int hold_ = 0;                           ///< updates left that reuse held_ (solve_every)
  ControlCommand held_;                    ///< the last solve's command
};

}  // namespace trolleybot::skills
