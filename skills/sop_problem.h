#pragma once
/// The sequential ordering problem (SOP, a TSP with precedence constraints):
/// an open path through all nodes from a fixed start, optionally to a fixed
/// end, with asymmetric arc costs and a precedence DAG. The paper (Sec. IV-C)
/// picks the robot's next target as the first target of such a path.

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace trolleybot::skills {

constexpr double kNoArc = std::numeric_limits<double>::infinity();

struct SopProblem {
  std::string name;
  int n = 0;
  /// n*n row-major; cost[i*n + j] is the cost of going from i to j; kNoArc = no arc.
  std::vector<double> cost;
  /// (a, b): a must be visited before b.
  std::vector<std::pair<int, int>> precedences;
  int start = 0;
  /// Fixed last node, or -1 for an open path (the cost back to the start is 0
  /// and the path may end anywhere).
  int end = -1;

  double at(int i, int j) const { return cost[static_cast<size_t>(i) * n + j]; }
};

/// Throws InputError (naming the problem) for a malformed problem: sizes,
/// NaN or negative costs, node indices out of range, the start with a
/// predecessor, the end with a successor, a cyclic precedence.
void validateSop(const SopProblem& p);

/// Sum of arc costs along `tour` (kNoArc when an arc is missing).
double tourCost(const SopProblem& p, const std::vector<int>& tour);

/// Whether `tour` visits every node once, starts (and ends) where it must and
/// respects every precedence; `why` says what is wrong.
bool isFeasibleTour(const SopProblem& p, const std::vector<int>& tour, std::string* why = nullptr);

/// The mission's instance (paper Sec. IV-B/C): node 0 is the robot, nodes
/// 1..m the targets with `cost` an (m+1)x(m+1) row-major matrix of path
/// lengths; `group[k]` in 1..5 is target k+1's group T1..T5, and every target
/// of T_i precedes every target of T_j for i < j. The path is open: the cost
/// from any target back to the robot is 0.
SopProblem groupedTargetsProblem(const std::vector<double>& cost, const std::vector<int>& group);

}  // namespace trolleybot::skills
