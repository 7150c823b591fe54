// Hybrid A* (directly, and segmented along the topological graph's route)
// against OMPL's RRT* and BIT* on Reeds–Shepp curves, all with
// the same footprint clearance check, on random start/goal queries in
// generated worlds and real floor plans (ground truth). Per world and
// planner: success over the queries any planner solved, median and 95th
// percentile planning time, and the path length relative to BIT*'s.
//
//   build/bench/planner_bench [--queries N] [--ompl-seconds S (0: skip OMPL)] [--weight W]
//                             [--reference-seconds S (BIT* given S as the reference)] [--world SUBSTRING] [--data DIR]

#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "hw/sim/floor_grid.h"
#include "hw/sim/world_io.h"
#include "skills/planning/hybrid_astar.h"
#include "skills/planning/path_cost_oracle.h"
#include "skills/planning/sampling_planner.h"
#include "skills/planning/topological_graph.h"

using namespace trolleybot;

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
}

struct Outcome {
  bool found = false;
  double ms = 0.0, length = 0.0;
};

Outcome runOmpl(const std::string& which, const skills::HybridAStar& checker, const Pose2& a, const Pose2& b,
                double seconds) {
  skills::SamplingPlannerOptions o;
  o.kind = which == "rrtstar" ? skills::SamplingPlannerOptions::Kind::kRrtStar
                              : skills::SamplingPlannerOptions::Kind::kBitStar;
  o.seconds = seconds;
  const auto t0 = std::chrono::steady_clock::now();
  const skills::PlanResult r = skills::planSampling(checker, a, b, o);
  Outcome out;
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.found = r.found();
  out.length = r.length;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int queries = 20;
  double ompl_seconds = 1.0;
  double weight = 1.0;             // Hybrid A*'s heuristic weight
  double reference_seconds = 0.0;  // > 0: BIT* with this budget as the near-optimal reference
  std::string only;                // a substring of the worlds to run
  std::string data = TROLLEYBOT_SHARED_DATA;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--queries")) queries = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--ompl-seconds")) ompl_seconds = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--data")) data = argv[i + 1];
    if (!std::strcmp(argv[i], "--weight")) weight = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--reference-seconds")) reference_seconds = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--world")) only = argv[i + 1];
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(1);
  std::vector<std::string> worlds{"gen:office?seed=1&trolleys=0", "gen:terminal?seed=1&trolleys=0"};
  for (const char* plan : {"office_a_furnitures.png", "lab_ipa_furnitures.png"}) {
    const std::string p = data + "/floorplans/ipa/" + plan;
    if (std::filesystem::exists(p)) worlds.push_back(p + "?resolution=0.05");
  }
  const hw::sim::BaseOptions base;
  const skills::VehicleGeometry v = skills::vehicleGeometryOf(base);
  skills::HybridAStarOptions hopt;
  hopt.heuristic_weight = weight;
  std::printf("%-40s %-12s %8s %10s %10s %12s %12s\n", "world", "planner", "success", "median ms", "p95 ms",
              "len / BIT*", "len / ref");
  for (const std::string& spec : worlds) {
    if (spec.find(only) == std::string::npos) continue;
    const hw::sim::World world = hw::sim::loadWorld(spec);
    const OccupancyGrid2D grid = hw::sim::blockingGrid(world, base, 0.05, false);
    const skills::HybridAStar astar(grid, v, hopt);
    // Random valid queries, the same for every planner (seeded).
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> ux(world.bounds_min.x(), world.bounds_max.x()),
        uy(world.bounds_min.y(), world.bounds_max.y()), uyaw(-M_PI, M_PI);
    auto sample = [&] {
      for (;;) {
        const Pose2 p{ux(rng), uy(rng), uyaw(rng)};
        if (astar.footprintClearance(p) >= hopt.clearance_margin + 0.1) return p;
      }
    };
    std::vector<std::pair<Pose2, Pose2>> qs;
    while (static_cast<int>(qs.size()) < queries) {
      const Pose2 a = sample(), b = sample();
      if ((a.position() - b.position()).norm() > 3.0) qs.push_back({a, b});
    }
    // The topological graph over the same obstacles as polygons (built once
    // per world; the mission builds it locally around the robot).
    const auto g0 = std::chrono::steady_clock::now();
    const skills::TopologicalGraph graph(hw::sim::blockingPolygons(world, base, false), world.bounds_min,
                                         world.bounds_max);
    const double graph_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - g0).count();
    std::printf("%-40s %-12s %zu nodes, built in %.0f ms\n",
                std::filesystem::path(spec).filename().string().substr(0, 40).c_str(), "graph", graph.nodes().size(),
                graph_ms);
    std::vector<Outcome> ha, seg, rrt, bit, ref;
    for (const auto& [a, b] : qs) {
      const auto t0 = std::chrono::steady_clock::now();
      const skills::PlanResult r = astar.plan(a, b);
      ha.push_back({r.found(), std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
                    r.length});
      const auto s0 = std::chrono::steady_clock::now();
      const skills::SegmentedPlan sp = skills::planSegmented(astar, graph, a, b);
      seg.push_back({sp.plan.found(),
                     std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - s0).count(),
                     sp.plan.length});
      if (ompl_seconds > 0) {  // 0: our planners only
        rrt.push_back(runOmpl("rrtstar", astar, a, b, ompl_seconds));
        bit.push_back(runOmpl("bitstar", astar, a, b, ompl_seconds));
      } else {
        rrt.push_back({});
        bit.push_back({});
      }
      ref.push_back(reference_seconds > 0 ? runOmpl("bitstar", astar, a, b, reference_seconds) : Outcome{});
      std::fflush(stdout);
    }
    // The path-cost oracle on the same queries: its length over Hybrid A*'s.
    skills::PathCostOracle oracle(v);
    oracle.setGrid(grid);
    std::vector<double> oracle_ratio;
    for (int i = 0; i < queries; ++i) {
      if (!ha[i].found) continue;
      const std::vector<double> c = oracle.costMatrix({qs[i].first.position(), qs[i].second.position()});
      if (std::isfinite(c[1])) oracle_ratio.push_back(c[1] / ha[i].length);
    }
    // 50 targets: a cold matrix, then the same targets again (cached rows).
    std::vector<Vec2> targets;
    for (int i = 0; i < 50; ++i) targets.push_back(sample().position());
    skills::PathCostOracle timed(v);
    timed.setGrid(grid);
    const auto c0 = std::chrono::steady_clock::now();
    timed.costMatrix(targets);
    const auto c1 = std::chrono::steady_clock::now();
    timed.costMatrix(targets);
    const auto c2 = std::chrono::steady_clock::now();
    std::printf(
        "%-40s %-12s oracle / Hybrid A* length: median %.3f, min %.3f, max %.3f; 50 targets: cold %.1f ms, cached %.2f "
        "ms\n",
        std::filesystem::path(spec).filename().string().substr(0, 40).c_str(), "oracle", percentile(oracle_ratio, 0.5),
        percentile(oracle_ratio, 0.0), percentile(oracle_ratio, 0.999),
        std::chrono::duration<double, std::milli>(c1 - c0).count(),
        std::chrono::duration<double, std::milli>(c2 - c1).count());
    // Feasible: some planner found a path.
    int feasible = 0;
    for (int i = 0; i < queries; ++i)
      feasible += ha[i].found || seg[i].found || rrt[i].found || bit[i].found || ref[i].found;
    for (const auto& [name, out] : std::vector<std::pair<std::string, std::vector<Outcome>*>>{
             {"hybrid_astar", &ha}, {"topo+hybrid", &seg}, {"rrtstar", &rrt}, {"bitstar", &bit}}) {
      int ok = 0;
      std::vector<double> ms, ratio, ref_ratio;
      for (int i = 0; i < queries; ++i) {
        ms.push_back((*out)[i].ms);
        if (!(*out)[i].found) continue;
        ++ok;
        if (bit[i].found) ratio.push_back((*out)[i].length / bit[i].length);
        if (ref[i].found) ref_ratio.push_back((*out)[i].length / ref[i].length);
      }
      char succ[32];
      std::snprintf(succ, sizeof succ, "%d/%d", ok, feasible);
      std::printf("%-40s %-12s %8s %10.1f %10.1f %12.3f %12.3f\n",
                  std::filesystem::path(spec).filename().string().substr(0, 40).c_str(), name.c_str(), succ,
                  percentile(ms, 0.5), percentile(ms, 0.95), percentile(ratio, 0.5), percentile(ref_ratio, 0.5));
    }
  }
  return 0;
}
