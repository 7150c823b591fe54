// NMPC solve time at N = 20 (target: median <= 8 ms, 95th percentile <= 15 ms):
// closed-loop tracking of a 3 m circle at 1 m/s from 0.3 m off it, each
// solve warm-started from the last, as the controller runs at 10 Hz.
//
//   taskset -c 0 build/bench/control_bench --benchmark_repetitions=5
//   build/bench/control_bench --warm-duals --warm-mu 1e-4   # the dual warm start, its barrier parameter

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "skills/control/nmpc.h"

using namespace trolleybot::skills;

namespace {

// --warm-duals and --warm-mu MU (before Google Benchmark's own flags).
bool g_warm_duals = false;
double g_warm_mu = 0.0;

void BM_NmpcCircle(benchmark::State& st) {
  const VehicleGeometry v;
  NmpcOptions o;
  o.horizon = static_cast<int>(st.range(0));
  o.warm_start_duals = g_warm_duals;
  if (g_warm_mu > 0.0) o.warm_mu_init = g_warm_mu;
  Nmpc nmpc(v, o);
  const double R = 3.0, w = 1.0 / R;
  VehicleState s{{0.0, -0.3, 0.0}, 1.0, 0.0};
  double t = 0.0;
  int64_t iterations = 0, solves = 0;
  std::vector<double> ms;
  for (auto _ : st) {
    std::vector<ReferencePoint> ref;
    for (int k = 1; k <= o.horizon; ++k) {
      const double tk = t + k * o.dt;
      ref.push_back({{R * std::sin(w * tk), R - R * std::cos(w * tk), w * tk}, 1.0});
    }
    const auto t0 = std::chrono::steady_clock::now();
    const NmpcResult r = nmpc.solve(s, ref);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    iterations += r.iterations;
    ++solves;
    // The vehicle moves on (outside the timing would hide nothing: it is cheap).
    s.pose.x += o.dt * s.speed * std::cos(s.pose.yaw);
    s.pose.y += o.dt * s.speed * std::sin(s.pose.yaw);
    s.pose.yaw += o.dt * s.speed * std::tan(s.steer) / v.wheelbase;
    s.speed = r.command.speed;
    s.steer = r.command.steer;
    t += o.dt;
  }
  std::sort(ms.begin(), ms.end());
  if (!ms.empty()) {
    st.counters["p50_ms"] = ms[ms.size() / 2];
    st.counters["p95_ms"] = ms[std::min(ms.size() - 1, ms.size() * 95 / 100)];
  }
  st.counters["ipopt_iterations"] = benchmark::Counter(static_cast<double>(iterations) / std::max<int64_t>(1, solves));
}
BENCHMARK(BM_NmpcCircle)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // Our flags first; the rest are Google Benchmark's.
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--warm-duals"))
      g_warm_duals = true;
    else if (!std::strcmp(argv[i], "--warm-mu") && i + 1 < argc)
      g_warm_mu = std::atof(argv[++i]);
    else
      rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
