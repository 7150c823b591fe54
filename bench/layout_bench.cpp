// The hybrid mapper's layout update (room segmentation, ids, polygons, wall
// segments) and the frontiers on a whole-sweep map: the HybridMapper maps
// every scan of the world's oracle sweep once (about a minute for the
// terminal), saves it, and each benchmark loads it with its options and
// times HybridMapper::updateLayout(). Compare the variants in one run; CPU
// time is the column to read on a shared machine. The same maps time the
// re-alignment's searches (nodes/localizer.h): the whole map's walls
// (ScanMatcher::matchGlobally) against the window about a known pose.
//
//   build/bench/layout_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include <unistd.h>

#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "world_model/hybrid_mapper.h"
#include "world_model/ndt_map.h"
#include "world_model/scan_matcher.h"

namespace {

using namespace trolleybot;

/// The saved maps' directories, removed at exit.
struct SavedMaps {
  std::map<std::string, std::string> dirs;
  ~SavedMaps() {
    std::error_code ec;
    for (const auto& [kind, dir] : dirs) std::filesystem::remove_all(dir, ec);
  }
};

/// Each new scan of the whole-coverage sweep of `kind` (seed 1), in order.
void forEachSweepScan(const std::string& kind, const std::function<void(const Scan&)>& take) {
  const hw::sim::World w = hw::sim::loadWorld("gen:" + kind + "?seed=1&trolleys=8");
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  double last = -1.0;
  hw::sim::runCoverageSweep(
      sim, 3000.0, 0.99,
      [&](const hw::sim::Simulator& s) {
        const hw::sim::SimScan* scan = s.lastScan();
        if (!scan || scan->scan.stamp <= last) return;
        last = scan->scan.stamp;
        take(scan->scan);
      },
      0.1);
}

/// The directory of the saved whole-sweep map of `kind` (built on first use).
std::string sweptMap(const std::string& kind) {
  static SavedMaps saved;
  auto& done = saved.dirs;
  auto it = done.find(kind);
  if (it != done.end()) return it->second;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("trolleybot_layout_bench_" + kind + "_" + std::to_string(::getpid())))
          .string();
  world_model::HybridMapper mapper({}, RobotModel{});
  forEachSweepScan(kind, [&](const Scan& scan) { mapper.update(scan); });
  mapper.updateLayout();
  mapper.save(dir);
  done[kind] = dir;
  return dir;
}

void layout(benchmark::State& state, const std::string& kind, int coarsening, bool wall_gaps = true) {
  world_model::WorldModelOptions o;
  o.mapper.layout_coarsening = coarsening;
  if (!wall_gaps) o.rooms.max_wall_gap = 0.0;
  world_model::HybridMapper m = world_model::HybridMapper::load(sweptMap(kind), o, RobotModel{});
  m.updateLayout();  // the first update after a load freezes what is complete; the rest are alike
  double layout_ms = 0.0, frontiers_ms = 0.0;
  for (auto _ : state) {
    m.updateLayout();
    layout_ms += m.lastTimes().layout_ms;
    frontiers_ms += m.lastTimes().frontiers_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["layout_ms"] = layout_ms / n;
  state.counters["frontiers_ms"] = frontiers_ms / n;
  state.counters["rooms"] = static_cast<double>(m.map().rooms.size());
  state.counters["cells"] = static_cast<double>(m.map().walls.cells.size());
  double complete = 0.0, all = 0.0;
  for (const world_model::MapRoom& r : m.map().rooms) {
    all += r.cells;
    complete += r.complete ? r.cells : 0;
  }
  state.counters["complete_share"] = all > 0 ? complete / all : 0.0;
}
void BM_LayoutOffice(benchmark::State& s) { layout(s, "office", 1); }
void BM_LayoutTerminal(benchmark::State& s) { layout(s, "terminal", 1); }
void BM_LayoutTerminal_Coarse2(benchmark::State& s) { layout(s, "terminal", 2); }
// Without the doors from the wall geometry (rooms.max_wall_gap = 0).
void BM_LayoutOffice_NoWallGaps(benchmark::State& s) { layout(s, "office", 1, false); }
void BM_LayoutTerminal_NoWallGaps(benchmark::State& s) { layout(s, "terminal", 1, false); }

/// A scan at the world's start (the robot as the sweep's map knows it).
Scan startScan(const std::string& kind) {
  const hw::sim::World w = hw::sim::loadWorld("gen:" + kind + "?seed=1&trolleys=8");
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  std::optional<Scan> scan;
  while (!scan) {
    sim.command({0.0, 0.0});
    sim.step();
    scan = sim.pollScan();
  }
  return *scan;
}

/// `global`: the whole map, every heading (the localizer's step: a cell at
/// its 14 m field radius); else the window of realign_xy 1 m and 15° about
/// the true pose, on the localizer's wide grid (0.1 m, 0.5°).
void realign(benchmark::State& state, const std::string& kind, bool global) {
  world_model::HybridMapper m = world_model::HybridMapper::load(sweptMap(kind), {}, RobotModel{});
  const Scan scan = startScan(kind);
  world_model::ScanMatchOptions o;
  o.search_xy = 1.0;
  o.search_yaw = 15.0 * M_PI / 180.0;
  o.step_xy = 0.1;
  o.step_yaw = 0.5 * M_PI / 180.0;
  world_model::ScanMatcher matcher(o);
  const OccupancyGrid2D& walls = m.map().walls;
  double error = 0.0, evaluations = 0.0, ratio = 0.0;
  for (auto _ : state) {
    if (global) {
      matcher.setMap(walls);
      const world_model::GlobalScanMatch g = matcher.matchGlobally(scan, walls.resolution / 14.0, 2.0);
      error = (g.best.position() - scan.sensor_pose.position()).norm();
      evaluations = static_cast<double>(g.evaluations);
      ratio = g.score > 0.0 ? g.runner_up_score / g.score : 0.0;
    } else {
      matcher.setMap(walls, scan.sensor_pose.position(), 15.0);
      const world_model::ScanMatch r = matcher.match(scan, scan.sensor_pose);
      error = (r.pose.position() - scan.sensor_pose.position()).norm();
    }
  }
  state.counters["error_m"] = error;
  if (global) {
    state.counters["lookups"] = evaluations;
    state.counters["runner_up_ratio"] = ratio;
  }
  state.counters["cells"] = static_cast<double>(walls.cells.size());
}
/// The tracking's NDT map of `kind` from the whole sweep's scans (as the
/// localizer builds it: each scan's wall returns at its pose), built once.
const world_model::NdtMap& sweptNdt(const std::string& kind) {
  static std::map<std::string, world_model::NdtMap> built;
  auto it = built.find(kind);
  if (it != built.end()) return it->second;
  const world_model::ScanMatcher matcher{world_model::ScanMatchOptions{}};
  world_model::NdtMap ndt;
  forEachSweepScan(kind, [&](const Scan& scan) {
    std::vector<Vec2> pts = matcher.wallReturns(scan);
    for (Vec2& q : pts) q = scan.sensor_pose.transform(q);
    ndt.insert(pts);
  });
  return built.emplace(kind, std::move(ndt)).first->second;
}

/// One tracking step's NDT work on the start scan, thinned as the localizer
/// thins it (about 360 returns): `what` = "fit" (the Gauss-Newton fit at
/// the true pose), "covered" (the new-ground check there: each return finds
/// a cell at once) or "covered_new" (the same scan 500 m off the map: no
/// return finds a cell, the check's worst case).
void ndtStep(benchmark::State& state, const std::string& kind, const std::string& what) {
  const world_model::NdtMap& ndt = sweptNdt(kind);
  const Scan scan = startScan(kind);
  const std::vector<Vec2> returns = world_model::ScanMatcher{world_model::ScanMatchOptions{}}.wallReturns(scan);
  std::vector<Vec2> pts;
  const size_t step = std::max<size_t>(1, returns.size() / 360);
  for (size_t k = 0; k < returns.size(); k += step) pts.push_back(returns[k]);
  const Pose2 far{scan.sensor_pose.x + 500.0, scan.sensor_pose.y, scan.sensor_pose.yaw};
  double value = 0.0;
  world_model::NdtFit f;
  for (auto _ : state) {
    if (what == "fit") {
      f = ndt.fit(pts, scan.sensor_pose);
      value = (f.pose.position() - scan.sensor_pose.position()).norm();
    } else {
      value = ndt.covered(pts, what == "covered" ? scan.sensor_pose : far, 1.0);
    }
    benchmark::DoNotOptimize(value);
  }
  state.counters[what == "fit" ? "error_m" : "covered"] = value;
  if (what == "fit") {
    state.counters["ok"] = f.ok;
    state.counters["inliers"] = f.inliers;
    state.counters["guess_inliers"] = f.guess_inliers;
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["cells"] = static_cast<double>(ndt.cells());
}
void BM_NdtFitTerminal(benchmark::State& s) { ndtStep(s, "terminal", "fit"); }
void BM_NdtCoveredTerminal(benchmark::State& s) { ndtStep(s, "terminal", "covered"); }
void BM_NdtCoveredNewGroundTerminal(benchmark::State& s) { ndtStep(s, "terminal", "covered_new"); }

void BM_RealignWindowOffice(benchmark::State& s) { realign(s, "office", false); }
void BM_RealignWholeMapOffice(benchmark::State& s) { realign(s, "office", true); }
void BM_RealignWindowTerminal(benchmark::State& s) { realign(s, "terminal", false); }
void BM_RealignWholeMapTerminal(benchmark::State& s) { realign(s, "terminal", true); }

}  // namespace

BENCHMARK(BM_RealignWindowOffice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RealignWholeMapOffice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RealignWindowTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RealignWholeMapTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutOffice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutTerminal_Coarse2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutOffice_NoWallGaps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutTerminal_NoWallGaps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NdtFitTerminal)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NdtCoveredTerminal)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NdtCoveredNewGroundTerminal)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
