// Simulator benchmarks: one 64 x 1024 OS1-like scan in the terminal world
// (target: <= 5 ms median on one core), against the same scan without the
// uniform-grid index (every solid tested per column), and the office world.
//
//   build/bench/sim_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include "hw/sim/coverage.h"
#include "hw/sim/lidar.h"
#include "hw/sim/ray_caster.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"

namespace {

using namespace trolleybot;
using namespace trolleybot::hw::sim;

const World& terminal() {
  static const World w = loadWorld("gen:terminal?seed=1&trolleys=8");
  return w;
}
const World& office() {
  static const World w = loadWorld("gen:office?seed=1&trolleys=4");
  return w;
}

/// Scans from a ring of poses in the world's free space, one per iteration.
void scanLoop(benchmark::State& state, const World& w, double cell, double noise = 0.01) {
  RayCaster rc(w, cell);
  std::vector<Prism> parts;
  for (size_t i = 0; i < w.trolleys.size(); ++i) {
    for (const auto& p : TrolleyModel::parts(w.trolleys[i].pose, static_cast<int>(i))) parts.push_back(p);
  }
  rc.setMovable(parts);
  LidarOptions o;  // 64 x 1024, 10 m
  o.range_noise = noise;
  Lidar lidar(o);
  const std::vector<Pose2> poses{w.start, {w.start.x + 6, w.start.y + 3, 0.5}, {w.start.x + 12, w.start.y + 8, 1.0}};
  size_t k = 0, returns = 0;
  for (auto _ : state) {
    const size_t i = k++;
    const SimScan s = lidar.scan(rc, poses[i % poses.size()], 0.0, i);
    returns += s.scan.range.size();
    benchmark::DoNotOptimize(s.scan.points.data());
  }
  state.counters["beams/s"] = benchmark::Counter(static_cast<double>(returns), benchmark::Counter::kIsRate);
}

/// The ground-truth coverage's update from one sensor position, 1024 rays
/// cast for it (what the simulator added to each scan before the scan handed
/// its own rays' reach over), against the update from a scan's reaches.
void BM_CoverageObserveOffice(benchmark::State& state) {
  const World& w = office();
  RayCaster rc(w, 1.0);
  CoverageTracker cov(w, 0.1);
  const std::vector<Pose2> poses{w.start, {w.start.x + 6, w.start.y + 3, 0.5}, {w.start.x + 12, w.start.y + 8, 1.0}};
  size_t k = 0;
  for (auto _ : state) {
    const Pose2& p = poses[k++ % poses.size()];
    cov.observe(rc, p.position(), 1.0, 10.0, 1024, 0.0);
  }
}
BENCHMARK(BM_CoverageObserveOffice)->Unit(benchmark::kMillisecond);

void BM_CoverageFromScanOffice(benchmark::State& state) {
  const World& w = office();
  RayCaster rc(w, 1.0);
  CoverageTracker cov(w, 0.1);
  Lidar lidar(LidarOptions{});
  const std::vector<Pose2> poses{w.start, {w.start.x + 6, w.start.y + 3, 0.5}, {w.start.x + 12, w.start.y + 8, 1.0}};
  std::vector<SimScan> scans;
  for (size_t i = 0; i < poses.size(); ++i) scans.push_back(lidar.scan(rc, poses[i], 0.0, i));
  size_t k = 0;
  for (auto _ : state) {
    const SimScan& s = scans[k++ % scans.size()];
    cov.observeReaches(s.scan.sensor_pose.position(), s.scan.sensor_pose.yaw, s.horizontal_reach, 0.0);
  }
}
BENCHMARK(BM_CoverageFromScanOffice)->Unit(benchmark::kMillisecond);

void BM_ScanTerminal_Grid(benchmark::State& state) { scanLoop(state, terminal(), 1.0); }
void BM_ScanTerminal_NoIndex(benchmark::State& state) { scanLoop(state, terminal(), 1e4); }
void BM_ScanTerminal_Grid_Noiseless(benchmark::State& state) { scanLoop(state, terminal(), 1.0, 0.0); }
void BM_ScanOffice_Grid(benchmark::State& state) { scanLoop(state, office(), 1.0); }

}  // namespace

BENCHMARK(BM_ScanTerminal_Grid)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScanTerminal_NoIndex)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScanTerminal_Grid_Noiseless)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScanOffice_Grid)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
