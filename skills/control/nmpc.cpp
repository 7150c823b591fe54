#include "skills/control/nmpc.h"

#include "skills/target_options.h"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "common/errors.h"

namespace trolleybot::skills {

const char* toString(NmpcResult::Status s) {
  switch (s) {
    case NmpcResult::Status::kSolved: return "solved";
    case NmpcResult::Status::kIterationLimit: return "iteration_limit";
    case NmpcResult::Status::kFailed: return "failed";
  }
  return "?";
}

bool NmpcOptions::isValid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  // The tuning's ranges are its option table's (skills/target_options.cpp);
  // the limits come from robot.base (nmpcOptionsFor), checked here.
  if (!skillsNmpcOptionTable().check(*this, why)) return false;
  if (!(max_speed > 0.0 && max_reverse_speed >= 0.0 && max_accel > 0.0 && max_decel > 0.0 && max_steer_rate > 0.0))
    return fail("speed, acceleration and steering-rate limits must be positive");
  return true;
}

namespace {

using Ipopt::Index;
using Ipopt::Number;

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// The tracking problem of one control cycle as an Ipopt TNLP. Variables:
/// x_0..x_N (4 each: px, py, θ, v), then u_0..u_{N-1} (2 each: a, δ).
class TrackingProblem : public Ipopt::TNLP {
 public:
  TrackingProblem(const VehicleGeometry& v, const NmpcOptions& o) : veh_(v), o_(o), N_(o.horizon) {
    n_ = 4 * (N_ + 1) + 2 * N_;
    m_ = 4 * N_ + N_;
    // Hessian sparsity (lower triangle), entries accumulated by position.
    auto add = [&](int r, int c) {
      if (r < c) std::swap(r, c);
      if (!hess_index_.count({r, c})) {
        const int k = static_cast<int>(hess_rows_.size());
        hess_index_[{r, c}] = k;
        hess_rows_.push_back(r);
        hess_cols_.push_back(c);
      }
    };
    for (int k = 0; k <= N_; ++k)
      for (int i = 0; i < 4; ++i) add(X(k, i), X(k, i));
    for (int k = 0; k < N_; ++k) {
      add(X(k, 3), X(k, 2));
      add(U(k, 1), X(k, 3));
      add(U(k, 0), U(k, 0));
      add(U(k, 1), U(k, 1));
      if (k > 0) {
        add(U(k, 0), U(k - 1, 0));
        add(U(k, 1), U(k - 1, 1));
      }
    }
    z_.assign(n_, 0.0);
    zl_.assign(n_, 0.0);
    zu_.assign(n_, 0.0);
    lambda_.assign(m_, 0.0);
  }

  // Problem data of this cycle.
  VehicleState state;
  std::vector<ReferencePoint> ref;  ///< N points, yaws unwrapped
  double prev_accel = 0.0;
  // Results.
  std::vector<double> z_;  ///< the last solution (also the next start, shifted)
  /// Its multipliers: of the lower and upper bounds, of the constraints.
  std::vector<double> zl_, zu_, lambda_;
  double cost = 0.0;
  bool have_solution = false;

  int X(int k, int i) const { return 4 * k + i; }
  int U(int k, int j) const { return 4 * (N_ + 1) + 2 * k + j; }
  int n() const { return n_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac = 15 * N_ + 1 + 2 * (N_ - 1);
    nnz_h = static_cast<Index>(hess_rows_.size());
    style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    const double big = 1e19;
    for (int i = 0; i < n; ++i) {
      xl[i] = -big;
      xu[i] = big;
    }
    const double x0[4] = {state.pose.x, state.pose.y, state.pose.yaw, state.speed};
    for (int i = 0; i < 4; ++i) xl[X(0, i)] = xu[X(0, i)] = x0[i];
    for (int k = 1; k <= N_; ++k) {
      xl[X(k, 3)] = -o_.max_reverse_speed;
      xu[X(k, 3)] = o_.max_speed;
    }
    for (int k = 0; k < N_; ++k) {
      xl[U(k, 0)] = -o_.max_decel;
      xu[U(k, 0)] = o_.max_accel;
      xl[U(k, 1)] = -veh_.max_steer;
      xu[U(k, 1)] = veh_.max_steer;
    }
    for (int j = 0; j < 4 * N_; ++j) gl[j] = gu[j] = 0.0;
    const double rate = o_.max_steer_rate * o_.dt;
    gl[4 * N_] = state.steer - rate;
    gu[4 * N_] = state.steer + rate;
    for (int k = 1; k < N_; ++k) {
      gl[4 * N_ + k] = -rate;
      gu[4 * N_ + k] = rate;
    }
    (void)m;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(z_.begin(), z_.begin() + n, x);
    if (init_z) {
      std::copy(zl_.begin(), zl_.begin() + n, z_l);
      std::copy(zu_.begin(), zu_.begin() + n, z_u);
    }
    if (init_lambda) std::copy(lambda_.begin(), lambda_.begin() + m, lambda);
    return true;
  }

  double weight(int k) const { return k == N_ ? o_.terminal_factor : 1.0; }

  bool eval_f(Index, const Number* z, bool, Number& f) override {
    double c = 0.0;
    for (int k = 1; k <= N_; ++k) {
      const ReferencePoint& r = ref[k - 1];
      const double w = weight(k), ex = z[X(k, 0)] - r.pose.x, ey = z[X(k, 1)] - r.pose.y;
      const double eh = z[X(k, 2)] - r.pose.yaw, ev = z[X(k, 3)] - r.speed;
      c += w * (o_.w_position * (ex * ex + ey * ey) + o_.w_heading * eh * eh + o_.w_speed * ev * ev);
    }
    for (int k = 0; k < N_; ++k) {
      const double a = z[U(k, 0)], d = z[U(k, 1)];
      const double da = a - (k > 0 ? z[U(k - 1, 0)] : prev_accel), dd = d - (k > 0 ? z[U(k - 1, 1)] : state.steer);
      c += o_.w_accel * a * a + o_.w_steer * d * d + o_.w_accel_rate * da * da + o_.w_steer_rate * dd * dd;
    }
    f = c;
    return true;
  }

  bool eval_grad_f(Index n, const Number* z, bool, Number* g) override {
    std::fill(g, g + n, 0.0);
    for (int k = 1; k <= N_; ++k) {
      const ReferencePoint& r = ref[k - 1];
      const double w = weight(k);
      g[X(k, 0)] = 2 * w * o_.w_position * (z[X(k, 0)] - r.pose.x);
      g[X(k, 1)] = 2 * w * o_.w_position * (z[X(k, 1)] - r.pose.y);
      g[X(k, 2)] = 2 * w * o_.w_heading * (z[X(k, 2)] - r.pose.yaw);
      g[X(k, 3)] = 2 * w * o_.w_speed * (z[X(k, 3)] - r.speed);
    }
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < 2; ++j) {
        const double wu = j == 0 ? o_.w_accel : o_.w_steer, wr = j == 0 ? o_.w_accel_rate : o_.w_steer_rate;
        const double prev = k > 0 ? z[U(k - 1, j)] : (j == 0 ? prev_accel : state.steer);
        const double diff = z[U(k, j)] - prev;
        g[U(k, j)] += 2 * wu * z[U(k, j)] + 2 * wr * diff;
        if (k > 0) g[U(k - 1, j)] -= 2 * wr * diff;
      }
    }
    return true;
  }

  bool eval_g(Index, const Number* z, bool, Index, Number* g) override {
    const double dt = o_.dt, L = veh_.wheelbase;
    for (int k = 0; k < N_; ++k) {
      const double th = z[X(k, 2)], v = z[X(k, 3)], a = z[U(k, 0)], d = z[U(k, 1)];
      g[4 * k + 0] = z[X(k + 1, 0)] - z[X(k, 0)] - dt * v * std::cos(th);
      g[4 * k + 1] = z[X(k + 1, 1)] - z[X(k, 1)] - dt * v * std::sin(th);
      g[4 * k + 2] = z[X(k + 1, 2)] - th - dt * v * std::tan(d) / L;
      g[4 * k + 3] = z[X(k + 1, 3)] - v - dt * a;
    }
    g[4 * N_] = z[U(0, 1)];
    for (int k = 1; k < N_; ++k) g[4 * N_ + k] = z[U(k, 1)] - z[U(k - 1, 1)];
    return true;
  }

  bool eval_jac_g(Index, const Number* z, bool, Index, Index, Index* rows, Index* cols, Number* val) override {
    const double dt = o_.dt, L = veh_.wheelbase;
    int e = 0;
    auto put = [&](int r, int c, double v) {
      if (val)
        val[e] = v;
      else {
        rows[e] = r;
        cols[e] = c;
      }
      ++e;
    };
    for (int k = 0; k < N_; ++k) {
      const double th = z ? z[X(k, 2)] : 0.0, v = z ? z[X(k, 3)] : 0.0, d = z ? z[U(k, 1)] : 0.0;
      const double c = std::cos(th), s = std::sin(th), t = std::tan(d), sec2 = 1.0 + t * t;
      put(4 * k + 0, X(k + 1, 0), 1.0);
      put(4 * k + 0, X(k, 0), -1.0);
      put(4 * k + 0, X(k, 2), dt * v * s);
      put(4 * k + 0, X(k, 3), -dt * c);
      put(4 * k + 1, X(k + 1, 1), 1.0);
      put(4 * k + 1, X(k, 1), -1.0);
      put(4 * k + 1, X(k, 2), -dt * v * c);
      put(4 * k + 1, X(k, 3), -dt * s);
      put(4 * k + 2, X(k + 1, 2), 1.0);
      put(4 * k + 2, X(k, 2), -1.0);
      put(4 * k + 2, X(k, 3), -dt * t / L);
      put(4 * k + 2, U(k, 1), -dt * v * sec2 / L);
      put(4 * k + 3, X(k + 1, 3), 1.0);
      put(4 * k + 3, X(k, 3), -1.0);
      put(4 * k + 3, U(k, 0), -dt);
    }
    put(4 * N_, U(0, 1), 1.0);
    for (int k = 1; k < N_; ++k) {
      put(4 * N_ + k, U(k, 1), 1.0);
      put(4 * N_ + k, U(k - 1, 1), -1.0);
    }
    return true;
  }

  bool eval_h(Index, const Number* z, bool, Number sigma, Index, const Number* lambda, bool, Index, Index* rows,
              Index* cols, Number* val) override {
    const int nnz = static_cast<int>(hess_rows_.size());
    if (!val) {
      for (int i = 0; i < nnz; ++i) {
        rows[i] = hess_rows_[i];
        cols[i] = hess_cols_[i];
      }
      return true;
    }
    std::fill(val, val + nnz, 0.0);
    auto at = [&](int r, int c) -> double& {
      if (r < c) std::swap(r, c);
      return val[hess_index_.at({r, c})];
    };
    // Objective (times sigma).
    for (int k = 1; k <= N_; ++k) {
      const double w = 2 * weight(k) * sigma;
      at(X(k, 0), X(k, 0)) += w * o_.w_position;
      at(X(k, 1), X(k, 1)) += w * o_.w_position;
      at(X(k, 2), X(k, 2)) += w * o_.w_heading;
      at(X(k, 3), X(k, 3)) += w * o_.w_speed;
    }
    for (int k = 0; k < N_; ++k)
      for (int j = 0; j < 2; ++j) {
        const double wu = j == 0 ? o_.w_accel : o_.w_steer, wr = j == 0 ? o_.w_accel_rate : o_.w_steer_rate;
        at(U(k, j), U(k, j)) += sigma * (2 * wu + 2 * wr + (k + 1 < N_ ? 2 * wr : 0.0));
        if (k > 0) at(U(k, j), U(k - 1, j)) += -2 * wr * sigma;
      }
    // Constraints (times their multipliers).
    const double dt = o_.dt, L = veh_.wheelbase;
    for (int k = 0; k < N_; ++k) {
      const double th = z[X(k, 2)], v = z[X(k, 3)], d = z[U(k, 1)];
      const double c = std::cos(th), s = std::sin(th), t = std::tan(d), sec2 = 1.0 + t * t;
      const double l0 = lambda[4 * k], l1 = lambda[4 * k + 1], l2 = lambda[4 * k + 2];
      at(X(k, 2), X(k, 2)) += l0 * dt * v * c + l1 * dt * v * s;
      at(X(k, 3), X(k, 2)) += l0 * dt * s - l1 * dt * c;
      at(U(k, 1), X(k, 3)) += -l2 * dt * sec2 / L;
      at(U(k, 1), U(k, 1)) += -l2 * dt * v * 2.0 * sec2 * t / L;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* z, const Number* z_l, const Number* z_u, Index m,
                         const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(z, z + n, z_.begin());
    std::copy(z_l, z_l + n, zl_.begin());
    std::copy(z_u, z_u + n, zu_.begin());
    std::copy(lambda, lambda + m, lambda_.begin());
    cost = obj;
  }

 private:
  VehicleGeometry veh_;
  NmpcOptions o_;
  int N_, n_, m_;
  std::map<std::pair<int, int>, int> hess_index_;
  std::vector<Index> hess_rows_, hess_cols_;
};

}  // namespace

struct Nmpc::Impl {
  Ipopt::SmartPtr<TrackingProblem> problem;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  bool warm = false;
  bool solved_once = false;
  bool duals_set = false;  ///< whether Ipopt is set to start from the multipliers
};

Nmpc::Nmpc(const VehicleGeometry& vehicle, const NmpcOptions& options)
    : vehicle_(vehicle), options_(options), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("NMPC options", why);
  if (!vehicle_.isValid(&why)) throw InputError("vehicle geometry", why);
  impl_->problem = new TrackingProblem(vehicle_, options_);
  impl_->app = IpoptApplicationFactory();
  auto opts = impl_->app->Options();
  opts->SetIntegerValue("print_level", 0);
  opts->SetStringValue("sb", "yes");
  opts->SetIntegerValue("max_iter", options_.max_iterations);
  opts->SetStringValue("hessian_approximation", "exact");
  opts->SetNumericValue("tol", 1e-6);
  opts->SetNumericValue("acceptable_tol", 1e-4);
  opts->SetStringValue("mu_strategy", "monotone");
  opts->SetNumericValue("mu_init", 1e-2);
  opts->SetNumericValue("bound_push", 1e-6);
  opts->SetNumericValue("bound_frac", 1e-6);
  opts->SetIntegerValue("mumps_mem_percent", 5);
  opts->SetNumericValue("warm_start_bound_push", 1e-6);
  opts->SetNumericValue("warm_start_bound_frac", 1e-6);
  opts->SetNumericValue("warm_start_slack_bound_push", 1e-6);
  opts->SetNumericValue("warm_start_slack_bound_frac", 1e-6);
  opts->SetNumericValue("warm_start_mult_bound_push", 1e-6);
  if (impl_->app->Initialize() != Ipopt::Solve_Succeeded) throw InputError("NMPC", "Ipopt could not be initialised");
}

Nmpc::~Nmpc() = default;
Nmpc::Nmpc(Nmpc&&) noexcept = default;

void Nmpc::reset() { impl_->warm = false; }

NmpcResult Nmpc::solve(const VehicleState& state, const std::vector<ReferencePoint>& reference) {
  NmpcResult r;
  const int N = options_.horizon;
  // The safe answer whatever happens: brake, keep the wheel where it is.
  const double brake = std::max(0.0, std::abs(state.speed) - options_.max_decel * options_.dt);
  r.command = {std::copysign(brake, state.speed), std::isfinite(state.steer) ? state.steer : 0.0};
  if (static_cast<int>(reference.size()) != N) {
    r.reason = "the reference has " + std::to_string(reference.size()) + " points, the horizon " + std::to_string(N);
    return r;
  }
  if (!state.pose.isFinite() || !std::isfinite(state.speed) || !std::isfinite(state.steer)) {
    r.reason = "the state is not finite";
    r.command = {0.0, 0.0};
    return r;
  }
  for (const auto& p : reference)
    if (!p.pose.isFinite() || !std::isfinite(p.speed)) {
      r.reason = "the reference is not finite";
      return r;
    }
  TrackingProblem& pb = *impl_->problem;
  pb.state = state;
  pb.ref = reference;
  // Unwrap the reference headings along the horizon, starting near θ_0.
  double prev = state.pose.yaw;
  for (auto& p : pb.ref) {
    p.pose.yaw = prev + wrapAngle(p.pose.yaw - prev);
    prev = p.pose.yaw;
  }
  // Start: the last solution shifted by one step, or a roll-out at the current speed.
  std::vector<double>& z = pb.z_;
  if (impl_->warm) {
    pb.prev_accel = z[pb.U(0, 0)];
    // Every variable and its bound multipliers take the next step's value
    // (the last step keeps its own).
    auto shiftVariables = [&](std::vector<double>* v) {
      std::vector<double> shifted = *v;
      for (int k = 0; k < N; ++k)
        for (int i = 0; i < 4; ++i) shifted[pb.X(k, i)] = (*v)[pb.X(k + 1, i)];
      for (int k = 0; k + 1 < N; ++k)
        for (int j = 0; j < 2; ++j) shifted[pb.U(k, j)] = (*v)[pb.U(k + 1, j)];
      *v = std::move(shifted);
    };
    shiftVariables(&z);
    if (options_.warm_start_duals) {
      shiftVariables(&pb.zl_);
      shiftVariables(&pb.zu_);
      // Constraint rows: 4 dynamics rows per step, then one steering-rate row per step.
      std::vector<double>& l = pb.lambda_;
      for (int k = 0; k + 1 < N; ++k) {
        for (int i = 0; i < 4; ++i) l[4 * k + i] = l[4 * (k + 1) + i];
        l[4 * N + k] = l[4 * N + k + 1];
      }
    }
    // Re-anchor on the measured state, with the heading unwrapped like the reference.
    const double yaw_shift = state.pose.yaw - z[pb.X(0, 2)];
    const double unwrap = yaw_shift - wrapAngle(yaw_shift);
    for (int k = 0; k <= N; ++k) z[pb.X(k, 2)] += unwrap;
  } else {
    pb.prev_accel = 0.0;
    Pose2 p = state.pose;
    const double v = std::clamp(state.speed, -options_.max_reverse_speed, options_.max_speed);
    for (int k = 0; k <= N; ++k) {
      z[pb.X(k, 0)] = p.x;
      z[pb.X(k, 1)] = p.y;
      z[pb.X(k, 2)] = p.yaw;
      z[pb.X(k, 3)] = k == 0 ? state.speed : v;
      p = {p.x + options_.dt * v * std::cos(p.yaw), p.y + options_.dt * v * std::sin(p.yaw), p.yaw};
    }
    for (int k = 0; k < N; ++k) {
      z[pb.U(k, 0)] = 0.0;
      z[pb.U(k, 1)] = std::clamp(state.steer, -vehicle_.max_steer, vehicle_.max_steer);
    }
  }
  const std::vector<double> start = z;
  // A warm start of the multipliers too lets the barrier start near its end
  // (the shifted solution is close to the new one); a cold start begins at
  // mu_init 1e-2.
  const bool warm_duals = impl_->warm && options_.warm_start_duals;
  if (warm_duals != impl_->duals_set) {
    auto opts = impl_->app->Options();
    opts->SetStringValue("warm_start_init_point", warm_duals ? "yes" : "no");
    opts->SetNumericValue("mu_init", warm_duals ? options_.warm_mu_init : 1e-2);
    impl_->duals_set = warm_duals;
  }
  // The problem's structure never changes: after the first solve, Ipopt
  // re-optimises it (keeping its symbolic factorisation and set-up).
  const Ipopt::ApplicationReturnStatus status =
      impl_->solved_once ? impl_->app->ReOptimizeTNLP(impl_->problem) : impl_->app->OptimizeTNLP(impl_->problem);
  impl_->solved_once = true;
  const auto stats = impl_->app->Statistics();
  r.iterations = Ipopt::IsValid(stats) ? stats->IterationCount() : 0;
  const bool solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  const bool limit = status == Ipopt::Maximum_Iterations_Exceeded;
  bool finite = true;
  for (double x : z) finite &= std::isfinite(x);
  if ((!solved && !limit) || !finite) {
    r.status = NmpcResult::Status::kFailed;
    r.reason = "Ipopt returned status " + std::to_string(static_cast<int>(status));
    z = start;
    impl_->warm = false;
    return r;
  }
  if (limit) {
    // Accept an unfinished solve only when its dynamics hold.
    std::vector<double> g(5 * N);
    pb.eval_g(pb.n(), z.data(), true, 5 * N, g.data());
    double worst = 0.0;
    for (int j = 0; j < 4 * N; ++j) worst = std::max(worst, std::abs(g[j]));
    if (worst > 1e-3) {
      r.status = NmpcResult::Status::kFailed;
      r.reason = "the iteration limit was reached with the dynamics violated by " + std::to_string(worst);
      impl_->warm = false;
      return r;
    }
  }
  r.status = solved ? NmpcResult::Status::kSolved : NmpcResult::Status::kIterationLimit;
  r.cost = pb.cost;
  for (int k = 0; k <= N; ++k)
    r.predicted.push_back({{z[pb.X(k, 0)], z[pb.X(k, 1)], wrapAngle(z[pb.X(k, 2)])},
                           z[pb.X(k, 3)],
                           k < N ? z[pb.U(k, 1)] : z[pb.U(N - 1, 1)]});
  r.command = {z[pb.X(1, 3)], z[pb.U(0, 1)]};
  impl_->warm = true;
  return r;
}

NmpcOptions nmpcOptionsFor(const RobotBase& base, NmpcOptions tuning) {
  tuning.max_speed = base.max_speed;
  tuning.max_reverse_speed = base.max_reverse_speed;
  tuning.max_accel = base.max_accel;
  tuning.max_decel = base.max_decel;
  tuning.max_steer_rate = base.max_steer_rate;
  return tuning;
}

}  // namespace trolleybot::skills
