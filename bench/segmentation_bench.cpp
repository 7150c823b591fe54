// CloudSegmenter::segment() on 64 x 1024 scans of the terminal world
// (target <= 5 ms median on one core), with the paper's
// KD-tree membership against the raster lookup, and the office world.
//
//   taskset -c 0 build/bench/segmentation_bench --benchmark_min_warmup_time=1 --benchmark_repetitions=10
//   --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <functional>

#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/object_proposals.h"
#include "world_model/occupancy_layers.h"
#include "world_model/occupancy_map.h"

namespace {

using namespace trolleybot;

/// Scans along an oracle sweep, one every 2 s of simulated time.
const std::vector<Scan>& scans(const std::string& kind) {
  static std::map<std::string, std::vector<Scan>> cache;
  auto& v = cache[kind];
  if (v.empty()) {
    const hw::sim::World w = hw::sim::loadWorld("gen:" + kind + "?seed=1&trolleys=8");
    hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
    hw::sim::runCoverageSweep(
        sim, 200.0, 0.99,
        [&](const hw::sim::Simulator& s) {
          if (v.size() < 20) v.push_back(s.lastScan()->scan);
        },
        2.0);
  }
  return v;
}

void run(benchmark::State& state, const std::string& kind, bool kdtree,
         const std::function<void(world_model::CloudSegmenterOptions&)>& change = {}) {
  world_model::CloudSegmenterOptions o;
  o.kdtree_membership = kdtree;
  if (change) change(o);
  const world_model::CloudSegmenter seg(o);
  const auto& v = scans(kind);
  size_t k = 0;
  world_model::SegmentedScan::Timings sum;
  for (auto _ : state) {
    const auto r = seg.segment(v[k++ % v.size()]);
    benchmark::DoNotOptimize(r.walls.data());
    sum.range_image_ms += r.timings.range_image_ms;
    sum.ground_ceiling_ms += r.timings.ground_ceiling_ms;
    sum.contour_ms += r.timings.contour_ms;
    sum.polygons_ms += r.timings.polygons_ms;
    sum.membership_ms += r.timings.membership_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["range_image_ms"] = sum.range_image_ms / n;
  state.counters["ground_ceiling_ms"] = sum.ground_ceiling_ms / n;
  state.counters["contour_ms"] = sum.contour_ms / n;
  state.counters["polygons_ms"] = sum.polygons_ms / n;
  state.counters["membership_ms"] = sum.membership_ms / n;
}

void BM_SegmentTerminal_Raster(benchmark::State& s) { run(s, "terminal", false); }
void BM_SegmentTerminal_KdTree(benchmark::State& s) { run(s, "terminal", true); }
void BM_SegmentOffice_Raster(benchmark::State& s) { run(s, "office", false); }
// The two additions to the paper's wall separation, switched off one at a time.
void BM_SegmentTerminal_NoRowPolarScan(benchmark::State& s) {
  run(s, "terminal", false, [](auto& o) { o.wall_separator.row_polar_scan = false; });
}
void BM_SegmentTerminal_NoColumnCheck(benchmark::State& s) {
  run(s, "terminal", false, [](auto& o) { o.wall_separator.wall_depth_margin = 0.0; });
}

// Object proposals (Eq. 4) on the segmented terminal scans; the paper's
// "objects" column of Table II is 0.27-0.52 ms.
void BM_ObjectsTerminal(benchmark::State& state) {
  const world_model::CloudSegmenter seg(world_model::CloudSegmenterOptions{});
  const world_model::ObjectProposalExtractor ex{world_model::ObjectProposalOptions{}};
  const auto& v = scans("terminal");
  std::vector<world_model::SegmentedScan> segmented;
  for (const Scan& s : v) segmented.push_back(seg.segment(s));
  size_t k = 0;
  double proposals = 0, obstacles = 0;
  for (auto _ : state) {
    const size_t i = k++ % v.size();
    const auto x = ex.extract(v[i], segmented[i]);
    proposals += x.proposals.size();
    obstacles += x.obstacles.size();
    benchmark::DoNotOptimize(x.obstacles.data());
  }
  state.counters["proposals"] = proposals / state.iterations();
  state.counters["obstacles"] = obstacles / state.iterations();
}

// The occupancy layer (OctoMap + incremental M_o) over the 20 scans of a
// world, a fresh map per iteration; time per scan = Time / 20.
void occupancy(benchmark::State& state, const std::string& kind) {
  const world_model::CloudSegmenter seg(world_model::CloudSegmenterOptions{});
  const auto& v = scans(kind);
  std::vector<world_model::SegmentedScan> segmented;
  for (const Scan& s : v) segmented.push_back(seg.segment(s));
  for (auto _ : state) {
    world_model::OccupancyMap map(world_model::OccupancyOptions{});
    for (size_t i = 0; i < v.size(); ++i) {
      map.insert(v[i], segmented[i]);
      benchmark::DoNotOptimize(map.project().cells.data());
    }
  }
  state.counters["scans"] = static_cast<double>(v.size());
}
void BM_OccupancyOffice(benchmark::State& s) { occupancy(s, "office"); }
void BM_OccupancyTerminal(benchmark::State& s) { occupancy(s, "terminal"); }

// The 2D layers updated from each scan directly (band and walls-only M_o),
// the same scans; counters: agreement with the OctoMap M_o above over the
// cells both call known after all scans, and how many cells that is.
void layers(benchmark::State& state, const std::string& kind, bool pass_over = true) {
  const world_model::CloudSegmenter seg(world_model::CloudSegmenterOptions{});
  const auto& v = scans(kind);
  std::vector<world_model::SegmentedScan> segmented;
  for (const Scan& s : v) segmented.push_back(seg.segment(s));
  world_model::OccupancyOptions o;
  if (!pass_over) o.pass_over_margin = 10.0;  // every beam clears what it crosses (before stop 23)
  for (auto _ : state) {
    world_model::OccupancyLayers map(o);
    for (size_t i = 0; i < v.size(); ++i) map.insert(v[i], segmented[i]);
    benchmark::DoNotOptimize(map.scans());
  }
  world_model::OccupancyMap octo(world_model::OccupancyOptions{});
  world_model::OccupancyLayers flat(o);
  for (size_t i = 0; i < v.size(); ++i) {
    octo.insert(v[i], segmented[i]);
    flat.insert(v[i], segmented[i]);
  }
  int64_t both = 0;
  const double agree = agreementOnKnown(octo.project(), flat.band(), &both);
  state.counters["scans"] = static_cast<double>(v.size());
  state.counters["agree"] = agree;
  state.counters["known_both"] = static_cast<double>(both);
}
void BM_LayersOffice(benchmark::State& s) { layers(s, "office"); }
void BM_LayersTerminal(benchmark::State& s) { layers(s, "terminal"); }
void BM_LayersOffice_NoPassOver(benchmark::State& s) { layers(s, "office", false); }
void BM_LayersTerminal_NoPassOver(benchmark::State& s) { layers(s, "terminal", false); }

}  // namespace

BENCHMARK(BM_OccupancyOffice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OccupancyTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayersOffice)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayersTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayersOffice_NoPassOver)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LayersTerminal_NoPassOver)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ObjectsTerminal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentTerminal_Raster)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentTerminal_KdTree)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentOffice_Raster)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentTerminal_NoRowPolarScan)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentTerminal_NoColumnCheck)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
