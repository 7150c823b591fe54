// The NMPC on references it must follow: a straight line from a standstill,
// a circle, a start off the line; every bound held along the prediction; the
// braking fallback when the problem is infeasible or the input is bad.

#include "skills/control/nmpc.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/errors.h"

namespace trolleybot::skills {
namespace {

/// The bicycle the NMPC assumes, stepped once with (a, δ) for dt.
VehicleState step(const VehicleState& s, double speed, double steer, double dt, double wheelbase) {
  VehicleState n = s;
  n.pose.x += dt * s.speed * std::cos(s.pose.yaw);
  n.pose.y += dt * s.speed * std::sin(s.pose.yaw);
  n.pose.yaw += dt * s.speed * std::tan(s.steer) / wheelbase;
  n.speed = speed;
  n.steer = steer;
  return n;
}

/// Reference points along a curve of the time t.
template <typename Curve>
std::vector<ReferencePoint> horizon(const Curve& at, double t, const NmpcOptions& o) {
  std::vector<ReferencePoint> ref;
  for (int k = 1; k <= o.horizon; ++k) ref.push_back(at(t + k * o.dt));
  return ref;
}

void expectWithinBounds(const NmpcResult& r, const NmpcOptions& o, const VehicleGeometry& v, double steer0) {
  ASSERT_EQ(r.predicted.size(), static_cast<size_t>(o.horizon + 1));
  double prev_steer = steer0;
  for (size_t k = 1; k < r.predicted.size(); ++k) {
    const VehicleState& s = r.predicted[k];
    EXPECT_LE(s.speed, o.max_speed + 1e-6);
    EXPECT_GE(s.speed, -o.max_reverse_speed - 1e-6);
    const double accel = (s.speed - r.predicted[k - 1].speed) / o.dt;
    EXPECT_LE(accel, o.max_accel + 1e-5);
    EXPECT_GE(accel, -o.max_decel - 1e-5);
    const double steer = r.predicted[k - 1].steer;
    EXPECT_LE(std::abs(steer), v.max_steer + 1e-6);
    EXPECT_LE(std::abs(steer - prev_steer), o.max_steer_rate * o.dt + 1e-6);
    prev_steer = steer;
  }
}

TEST(Nmpc, FollowsAStraightLineFromAStandstill) {
  const VehicleGeometry v;
  NmpcOptions o;
  Nmpc nmpc(v, o);
  // Reference: accelerate at 0.8 m/s² up to 1 m/s along y = 0.
  auto line = [](double t) {
    const double s = t < 1.25 ? 0.4 * t * t : 0.625 + (t - 1.25);
    return ReferencePoint{{s, 0.0, 0.0}, std::min(1.0, 0.8 * t)};
  };
  VehicleState s;
  double worst_cte = 0.0;
  for (int i = 0; i < 60; ++i) {
    const NmpcResult r = nmpc.solve(s, horizon(line, i * o.dt, o));
    ASSERT_TRUE(r.ok()) << toString(r.status) << ": " << r.reason;
    expectWithinBounds(r, o, v, s.steer);
    s = step(s, r.command.speed, r.command.steer, o.dt, v.wheelbase);
    worst_cte = std::max(worst_cte, std::abs(s.pose.y));
  }
  EXPECT_LT(worst_cte, 1e-3);
  EXPECT_NEAR(s.speed, 1.0, 0.05);
  EXPECT_NEAR(s.pose.x, line(60 * o.dt).pose.x, 0.15);
}

TEST(Nmpc, ConvergesOntoACircleFromOffTheLine) {
  const VehicleGeometry v;
  NmpcOptions o;
  Nmpc nmpc(v, o);
  const double R = 3.0, w = 1.0 / R;  // 1 m/s on a 3 m circle centred at (0, 3)
  auto circle = [&](double t) { return ReferencePoint{{R * std::sin(w * t), R - R * std::cos(w * t), w * t}, 1.0}; };
  VehicleState s{{0.0, -0.3, 0.0}, 1.0, 0.0};  // 0.3 m outside the circle
  double late = 0.0;
  for (int i = 0; i < 150; ++i) {
    const NmpcResult r = nmpc.solve(s, horizon(circle, i * o.dt, o));
    ASSERT_TRUE(r.ok()) << r.reason;
    expectWithinBounds(r, o, v, s.steer);
    s = step(s, r.command.speed, r.command.steer, o.dt, v.wheelbase);
    const double cte = std::abs(std::hypot(s.pose.x, s.pose.y - R) - R);
    if (i >= 80) late = std::max(late, cte);
  }
  EXPECT_LT(late, 0.03) << "cross-track error on the circle after converging";
}

TEST(Nmpc, AnInfeasibleStartBrakesWithAStatus) {
  const VehicleGeometry v;
  NmpcOptions o;
  Nmpc nmpc(v, o);
  // 3 m/s is twice the speed limit, and braking at 2 m/s² cannot bring it
  // under 1.5 m/s in one step: no solution exists.
  VehicleState s{{0.0, 0.0, 0.0}, 3.0, 0.1};
  std::vector<ReferencePoint> ref;
  for (int k = 1; k <= o.horizon; ++k) ref.push_back({{0.3 * k, 0.0, 0.0}, 1.0});
  const NmpcResult r = nmpc.solve(s, ref);
  EXPECT_EQ(r.status, NmpcResult::Status::kFailed);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_LT(r.command.speed, 3.0);  // slower than now
  EXPECT_TRUE(std::isfinite(r.command.steer));
  // Bad input: a wrong horizon, a NaN state. Still a finite braking command.
  EXPECT_EQ(nmpc.solve(s, std::vector<ReferencePoint>(3)).status, NmpcResult::Status::kFailed);
  VehicleState nan = s;
  nan.pose.x = std::nan("");
  const NmpcResult n = nmpc.solve(nan, ref);
  EXPECT_EQ(n.status, NmpcResult::Status::kFailed);
  EXPECT_TRUE(std::isfinite(n.command.speed) && std::isfinite(n.command.steer));
  // And after the failure it solves normal problems again.
  VehicleState ok{{0.0, 0.0, 0.0}, 1.0, 0.0};
  EXPECT_TRUE(nmpc.solve(ok, ref).ok());
}

// Starting from the last solve's multipliers as well as its variables (the
// default) must reach the same solutions as starting from the variables
// alone, in fewer iterations: on the circle from off the line, through a
// jump of the reference (a re-plan) and with the speed limit active.
TEST(Nmpc, AWarmStartOfTheMultipliersReachesTheSameSolutionsInFewerIterations) {
  const VehicleGeometry v;
  NmpcOptions warm, primal;
  ASSERT_TRUE(warm.warm_start_duals);
  primal.warm_start_duals = false;
  Nmpc a(v, warm), b(v, primal);
  const double R = 3.0, w = 1.0 / R;
  auto circle = [&](double t) { return ReferencePoint{{R * std::sin(w * t), R - R * std::cos(w * t), w * t}, 1.0}; };
  // After 60 steps the reference jumps 0.5 m outwards and asks for more than
  // the speed limit allows.
  auto reference = [&](double t, bool jumped) {
    ReferencePoint p = circle(t);
    if (!jumped) return p;
    p.pose.x *= (R + 0.5) / R;
    p.speed = warm.max_speed + 0.5;
    return p;
  };
  VehicleState s{{0.0, -0.3, 0.0}, 1.0, 0.0};
  int iterations_warm = 0, iterations_primal = 0;
  double worst_speed = 0.0, worst_steer = 0.0;
  for (int i = 0; i < 120; ++i) {
    std::vector<ReferencePoint> ref;
    for (int k = 1; k <= warm.horizon; ++k) ref.push_back(reference((i + k) * warm.dt, i >= 60));
    const NmpcResult ra = a.solve(s, ref), rb = b.solve(s, ref);
    ASSERT_EQ(ra.status, NmpcResult::Status::kSolved) << "step " << i << ": " << ra.reason;
    ASSERT_EQ(rb.status, NmpcResult::Status::kSolved) << "step " << i << ": " << rb.reason;
    expectWithinBounds(ra, warm, v, s.steer);
    worst_speed = std::max(worst_speed, std::abs(ra.command.speed - rb.command.speed));
    worst_steer = std::max(worst_steer, std::abs(ra.command.steer - rb.command.steer));
    EXPECT_NEAR(ra.cost, rb.cost, 1e-4 * std::max(1.0, rb.cost)) << "step " << i;
    iterations_warm += ra.iterations;
    iterations_primal += rb.iterations;
    s = step(s, rb.command.speed, rb.command.steer, warm.dt, v.wheelbase);  // both see the same states
  }
  EXPECT_LT(worst_speed, 1e-3);
  EXPECT_LT(worst_steer, 1e-3);
  EXPECT_LT(iterations_warm, 0.75 * iterations_primal) << iterations_warm << " against " << iterations_primal;
}

TEST(Nmpc, SameInputSameCommand) {
  const VehicleGeometry v;
  Nmpc a(v), b(v);
  std::vector<ReferencePoint> ref;
  for (int k = 1; k <= 20; ++k) ref.push_back({{0.1 * k, 0.02 * k, 0.2}, 0.8});
  const VehicleState s{{0.0, 0.0, 0.1}, 0.5, 0.0};
  const NmpcResult ra = a.solve(s, ref), rb = b.solve(s, ref);
  ASSERT_TRUE(ra.ok());
  EXPECT_EQ(ra.command.speed, rb.command.speed);
  EXPECT_EQ(ra.command.steer, rb.command.steer);
  EXPECT_EQ(ra.iterations, rb.iterations);
}

TEST(Nmpc, BadOptionsAreInputErrors) {
  NmpcOptions o;
  o.horizon = 1;
  EXPECT_THROW(Nmpc(VehicleGeometry{}, o), InputError);
}

}  // namespace
}  // namespace trolleybot::skills
