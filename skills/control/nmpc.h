#pragma once
/// Nonlinear model-predictive tracking control (paper Sec. IV-D) for the
/// kinematic bicycle: state (x, y, θ, v), inputs (acceleration, steering
/// angle), horizon N steps of dt, bounds on speed, acceleration, steering
/// angle and steering rate; the cost tracks a time-parametrised reference
/// and penalises inputs and their rates. Solved with Ipopt (interior point)
/// through its C++ TNLP interface with the exact gradient, Jacobian and
/// Hessian; warm-started from the previous solution shifted by one step. An
/// iteration limit, never a clock, bounds a solve; a failed solve returns a
/// braking command with a status.

#include <memory>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "skills/planning/vehicle.h"

namespace trolleybot::skills {

struct NmpcOptions {
  int horizon = 20;                               ///< N
  double dt = 0.1;                                ///< [s]
  double max_speed = 1.5;                         ///< [m/s]
  double max_reverse_speed = 0.5;                 ///< [m/s]
  double max_accel = 1.0;                         ///< [m/s²]
  double max_decel = 2.0;                         ///< [m/s²]
  double max_steer_rate = 86.0 * M_PI / 180.0;    ///< [rad/s]
  double w_position = 10.0;                       ///< per m² of position error
  double w_heading = 5.0;                         ///< per rad²
  double w_speed = 1.0;                           ///< per (m/s)²
  double w_accel = 0.1, w_steer = 0.1;            ///< input costs
  double w_accel_rate = 0.5, w_steer_rate = 1.0;  ///< input-rate costs (per unit²/step)
  double terminal_factor = 5.0;                   ///< weight of the last state's tracking terms
  int max_iterations = 50;                        ///< Ipopt's iteration limit
  /// Start each solve from the last one's multipliers as well (shifted like
  /// the variables), with the barrier parameter at warm_mu_init: the shifted
  /// solution is already near the new one, and a barrier that starts at 1e-2
  /// spends most of its iterations driving μ down (4.6 -> 2.2 iterations a
  /// solve in bench/control_bench). A cold start (the first solve, after a
  /// reset or a failure) starts from the variables alone at μ = 1e-2.
  bool warm_start_duals = true;
  double warm_mu_init = 1e-7;
  bool isValid(std::string* why) const;
};

/// `tuning` with the base's speed, acceleration and steering-rate limits
/// (robot.base).
NmpcOptions nmpcOptionsFor(const RobotBase& base, NmpcOptions tuning = {});

/// One reference point per step k = 1..N.
struct ReferencePoint {
  Pose2 pose;
  double speed = 0.0;  ///< [m/s] signed: negative while reversing
};

struct VehicleState {
  Pose2 pose;
  double speed = 0.0;  ///< [m/s] signed
  double steer = 0.0;  ///< [rad] the current steering angle
};

struct ControlCommand {
  double speed = 0.0;  ///< [m/s] desired, signed
  double steer = 0.0;  ///< [rad] desired
};

struct NmpcResult {
  enum class Status { kSolved, kIterationLimit, kFailed };
  Status status = Status::kFailed;
  std::string reason;
  ControlCommand command;               ///< always safe: a brake when the solve failed
  std::vector<VehicleState> predicted;  ///< x_0..x_N when solved
  int iterations = 0;
  double cost = 0.0;
  bool ok() const { return status != Status::kFailed; }
};
const char* toString(NmpcResult::Status s);

class Nmpc {
 public:
  /// Throws InputError for invalid options or geometry.
  Nmpc(const VehicleGeometry& vehicle, const NmpcOptions& options = {});
  ~Nmpc();
  Nmpc(Nmpc&&) noexcept;

  /// `reference` holds N points (the reference at t + k·dt, k = 1..N).
  NmpcResult solve(const VehicleState& state, const std::vector<ReferencePoint>& reference);
  /// Forgets the warm start (after a re-plan).
  void reset();
  const NmpcOptions& options() const { return options_; }

 private:
  struct Impl;
  VehicleGeometry vehicle_;
  NmpcOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace trolleybot::skills
