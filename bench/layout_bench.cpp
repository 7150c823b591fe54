// The hybrid mapper's layout update (room segmentation, ids, polygons, wall
// segments) and the frontiers on a whole-sweep map: the HybridMapper maps
// every scan of the world's oracle sweep once (about a minute for the
// terminal), saves it, and each benchmark loads it with its options and
// times HybridMapper::updateLayout(). Compare the variants in one run; CPU
// time is the column to read on a shared machine.
//
//   build/bench/layout_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <string>

#include <unistd.h>

#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "world_model/hybrid_mapper.h"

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

/// The directory of the saved whole-sweep map of `kind` (built on first use).
std::string sweptMap(const std::string& kind) {
  static SavedMaps saved;
  auto& done = saved.dirs;
  auto it = done.find(kind);
  if (it != done.end()) return it->second;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("trolleybot_layout_bench_" + kind + "_" + std::to_string(::getpid())))
          .string();
  const hw::sim::World w = hw::sim::loadWorld("gen:" + kind + "?seed=1&trolleys=8");
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  world_model::HybridMapper mapper({}, RobotModel{});
  double last = -1.0;
  hw::sim::runCoverageSweep(
      sim, 3000.0, 0.99,
      [&](const hw::sim::Simulator& s) {
        const hw::sim::SimScan* scan = s.lastScan();
        if (!scan || scan->scan.stamp <= last) return;
        last = scan->scan.stamp;
        mapper.update(scan->scan);
      },
      0.1);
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

}  // namespace

BENCHMARK(BM_LayoutOffice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutTerminal_Coarse2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutOffice_NoWallGaps)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayoutTerminal_NoWallGaps)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
