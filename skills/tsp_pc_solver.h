#pragma once
/// TSP with precedence constraints (the sequential ordering problem): the
/// paper orders its targets with LKH (Helsgaun 2000); LKH is not packaged, so
/// this is our own solver.
///  - Exact Held–Karp dynamic programming over precedence-closed subsets,
///    used automatically for small instances (n <= exact_max_nodes).
///  - Otherwise an anytime iterated local search: a greedy precedence-feasible
///    construction, then SOP-3-exchange (Gambardella & Dorigo 2000): swaps of
///    two adjacent segments, which never reverse a segment (valid for
///    asymmetric costs) and are checked for feasibility incrementally, with
///    don't-look bits; 2-opt reversals of segments without internal
///    precedences, whose delta counts every reversed arc (so they are exact
///    for asymmetric costs); random feasible segment-swap kicks and restarts,
///    in the spirit of LKH's perturbation. Seeded and bounded by a kick count,
///    so that a mission's choice depends on (problem, seed, options) alone;
///    a wall-clock budget is opt-in (the `tsp solve/bench` commands).
///  - Warm start from a previous tour: the result is never worse than it.

#include <cstdint>
#include <string>
#include <vector>

#include "common/option_table.h"
#include "skills/sop_problem.h"

namespace trolleybot::skills {

struct TspPcOptions {
  int64_t max_iterations = 1000;  ///< kicks of the local search (-1: no limit, then time_limit must bound it)
  double time_limit = 0.0;        ///< [s] optional wall-clock budget (0: none). Not reproducible: never in a mission
  uint64_t seed = 1;
  int exact_max_nodes = 18;  ///< Held–Karp when the problem has at most this many nodes (memory 2^(n-1)·n·9 B)
  int max_segment = 0;       ///< longest segment in a 3-exchange (0 = no limit)
  bool isValid(std::string* why) const;
};
/// Its option table (the one range check).
const OptionTable<TspPcOptions>& tspPcOptionTable();

struct TspPcResult {
  enum class Status { kOptimal, kFeasible, kInfeasible };
  Status status = Status::kInfeasible;
  std::vector<int> tour;  ///< node order, from the start (to the end if fixed)
  double cost = 0.0;
  double seconds = 0.0;
  int64_t iterations = 0;
  /// The work done, in move evaluations (a 3-exchange or reversal delta, a
  /// kick's attempt, a Held–Karp relaxation): a count, not a clock, so that a
  /// mission can charge the solve to simulated time (TargetSelector).
  int64_t work = 0;
  std::string reason;  ///< why infeasible, or notes (warm start ignored, ...)
  bool provenOptimal() const { return status == Status::kOptimal; }
  bool feasible() const { return status != Status::kInfeasible; }
};

class TspPcSolver {
 public:
  explicit TspPcSolver(const TspPcOptions& options = {});
  /// Solves `problem` (validated first: a malformed one throws InputError).
  /// A problem for which no feasible order exists returns kInfeasible with a
  /// reason, never a wrong tour. `warm_start`, when given and feasible, is the
  /// starting solution.
  TspPcResult solve(const SopProblem& problem, const std::vector<int>* warm_start = nullptr) const;

  /// Held–Karp only (throws InputError when n exceeds 24).
  static TspPcResult solveExact(const SopProblem& problem);

 private:
  TspPcOptions options_;
};

}  // namespace trolleybot::skills
