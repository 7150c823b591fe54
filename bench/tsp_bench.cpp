// TSP-PC solver on exploration-size instances: 20-80 targets in
// four precedence groups with Euclidean-like asymmetric costs, the shape of
// the mission's target-selection problem (paper Sec. IV-C). For each size and
// seed: a 1 s reference run, then the configurations the mission could use;
// prints median solve time and the gap to the reference. The "warm" rows
// start from the previous cycle's tour as the mission does: the tour a
// 1000-kick solve found for the same targets with every cost changed by up
// to ±10 % (the map and the robot moved in between). "evals/ms" is the
// solver's work count (TspPcResult::work) per millisecond, median over the
// seeds: what calibrates the simulated time a mission charges for a solve.
//
//   build/bench/tsp_bench [--seeds N] [--reference-seconds S]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "skills/testing/random_sop.h"
#include "skills/tsp_pc_solver.h"

using namespace trolleybot::skills;

namespace {

struct Config {
  const char* name;
  double time_limit;
  int64_t iterations;
  int max_segment;
  bool warm = false;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  double reference_seconds = 1.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seeds")) seeds = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--reference-seconds")) reference_seconds = std::atof(argv[i + 1]);
  }
  // The segment caps were tried too (max_segment 6 and 12): worse at 40-80 targets.
  const std::vector<Config> configs{{"4 ms", 0.004, -1, 0},          {"1000 kicks", 0.0, 1000, 0},
                                    {"100 kicks", 0.0, 100, 0},      {"300 kicks", 0.0, 300, 0},
                                    {"100 warm", 0.0, 100, 0, true}, {"300 warm", 0.0, 300, 0, true}};
  std::printf("%-8s %-12s %12s %12s %12s %10s %12s\n", "targets", "config", "median ms", "mean gap %", "max gap %",
              "at ref", "evals/ms");
  for (int m : {12, 17, 20, 40, 60, 80}) {
    std::vector<double> ref_cost(seeds);
    std::vector<SopProblem> problems;
    std::vector<std::vector<int>> previous(seeds);
    for (int s = 0; s < seeds; ++s) {
      const std::vector<double> cost = trolleybot::skills::testing::euclideanLikeCosts(m + 1, 1000 + s);
      const std::vector<int> groups = trolleybot::skills::testing::randomGroups(m, 1000 + s);
      problems.push_back(groupedTargetsProblem(cost, groups));
      {  // the previous cycle: costs off by up to ±10 %
        std::vector<double> before = cost;
        uint64_t x = 0x9e3779b97f4a7c15ULL * (s + 1);
        for (double& c : before) {
          x ^= x << 13, x ^= x >> 7, x ^= x << 17;
          c *= 0.9 + 0.2 * static_cast<double>(x >> 11) * 0x1.0p-53;
        }
        TspPcOptions o;
        o.max_iterations = 1000;
        o.seed = 5;
        previous[s] = TspPcSolver(o).solve(groupedTargetsProblem(before, groups)).tour;
      }
      TspPcOptions o;
      o.time_limit = reference_seconds;
      o.max_iterations = -1;
      o.seed = 77;
      ref_cost[s] = TspPcSolver(o).solve(problems[s]).cost;
    }
    for (const auto& c : configs) {
      std::vector<double> ms, gaps, rate;
      int at_ref = 0;
      for (int s = 0; s < seeds; ++s) {
        TspPcOptions o;
        o.time_limit = c.time_limit;
        o.max_iterations = c.iterations;
        o.max_segment = c.max_segment;
        o.seed = 1 + s;
        const auto t0 = std::chrono::steady_clock::now();
        const TspPcResult r = TspPcSolver(o).solve(problems[s], c.warm ? &previous[s] : nullptr);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        rate.push_back(static_cast<double>(r.work) / std::max(1e-6, ms.back()));
        const double gap = 100.0 * (r.cost - ref_cost[s]) / ref_cost[s];
        gaps.push_back(gap);
        at_ref += gap <= 1e-9;
      }
      double mean = 0.0;
      for (double g : gaps) mean += g;
      mean /= gaps.size();
      std::printf("%-8d %-12s %12.2f %12.3f %12.3f %7d/%d %12.0f\n", m, c.name, median(ms), mean,
                  *std::max_element(gaps.begin(), gaps.end()), at_ref, seeds, median(rate));
      std::fflush(stdout);
    }
  }
  return 0;
}
