#include "skills/sop_problem.h"

#include <cmath>
#include <sstream>

#include "common/errors.h"

namespace trolleybot::skills {

void validateSop(const SopProblem& p) {
  const std::string where = p.name.empty() ? "SOP problem" : p.name;
  if (p.n < 1) throw InputError(where, "needs at least one node");
  if (p.cost.size() != static_cast<size_t>(p.n) * p.n) {
    throw InputError(where, "cost matrix has " + std::to_string(p.cost.size()) + " entries, expected " +
                                std::to_string(p.n) + "x" + std::to_string(p.n));
  }
  for (size_t k = 0; k < p.cost.size(); ++k) {
    const double c = p.cost[k];
    if (std::isnan(c) || c < 0.0) {
      std::ostringstream os;
      os << "cost from " << k / p.n << " to " << k % p.n << " is " << c << "; costs must be >= 0 (or no arc)";
      throw InputError(where, os.str());
    }
  }
  if (p.start < 0 || p.start >= p.n) throw InputError(where, "start node out of range");
  if (p.end >= p.n || (p.end == p.start && p.n > 1))
    throw InputError(where, "end node out of range or equal to the start");
  std::vector<std::vector<int>> succ(p.n);
  std::vector<int> indeg(p.n, 0);
  for (const auto& [a, b] : p.precedences) {
    if (a < 0 || b < 0 || a >= p.n || b >= p.n) throw InputError(where, "precedence names a node out of range");
    if (a == b) throw InputError(where, "node " + std::to_string(a) + " cannot precede itself");
    if (b == p.start) throw InputError(where, "the start node " + std::to_string(b) + " cannot have a predecessor");
    if (a == p.end) throw InputError(where, "the end node " + std::to_string(a) + " cannot have a successor");
    succ[a].push_back(b);
    ++indeg[b];
  }
  // Kahn's algorithm: nodes left over lie on a cycle.
  std::vector<int> queue;
  for (int i = 0; i < p.n; ++i)
    if (indeg[i] == 0) queue.push_back(i);
  size_t done = 0;
  while (done < queue.size()) {
    const int x = queue[done++];
    for (int y : succ[x])
      if (--indeg[y] == 0) queue.push_back(y);
  }
  if (done < static_cast<size_t>(p.n)) {
    std::string cycle;
    for (int i = 0; i < p.n && cycle.size() < 60; ++i)
      if (indeg[i] > 0) cycle += (cycle.empty() ? "" : ", ") + std::to_string(i);
    throw InputError(where, "cyclic precedence constraints (nodes on or after a cycle: " + cycle + ")");
  }
}

double tourCost(const SopProblem& p, const std::vector<int>& tour) {
  double c = 0.0;
  for (size_t k = 0; k + 1 < tour.size(); ++k) c += p.at(tour[k], tour[k + 1]);
  return c;
}

bool isFeasibleTour(const SopProblem& p, const std::vector<int>& tour, std::string* why) {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (tour.size() != static_cast<size_t>(p.n))
    return fail("tour has " + std::to_string(tour.size()) + " nodes, expected " + std::to_string(p.n));
  std::vector<int> pos(p.n, -1);
  for (size_t k = 0; k < tour.size(); ++k) {
    const int x = tour[k];
    if (x < 0 || x >= p.n) return fail("node out of range");
    if (pos[x] >= 0) return fail("node " + std::to_string(x) + " visited twice");
    pos[x] = static_cast<int>(k);
  }
  if (tour.front() != p.start) return fail("tour does not begin at the start node");
  if (p.end >= 0 && tour.back() != p.end) return fail("tour does not finish at the end node");
  for (const auto& [a, b] : p.precedences)
    if (pos[a] > pos[b]) return fail(std::to_string(a) + " must precede " + std::to_string(b));
  if (!std::isfinite(tourCost(p, tour))) return fail("tour uses a missing arc");
  return true;
}

SopProblem groupedTargetsProblem(const std::vector<double>& cost, const std::vector<int>& group) {
  SopProblem p;
  p.name = "grouped targets";
  p.n = static_cast<int>(group.size()) + 1;
  if (cost.size() != static_cast<size_t>(p.n) * p.n) throw InputError(p.name, "cost matrix does not match the targets");
  p.cost = cost;
  for (int i = 1; i < p.n; ++i) p.cost[static_cast<size_t>(i) * p.n] = 0.0;  // back to the robot: free
  p.start = 0;
  p.end = -1;
  // Each target is preceded by every target of the nearest lower non-empty
  // group; the rest of "T_i before T_j" follows by transitivity.
  std::vector<std::vector<int>> members(6);
  for (size_t k = 0; k < group.size(); ++k) {
    if (group[k] < 1 || group[k] > 5) throw InputError(p.name, "target group must be 1..5");
    members[group[k]].push_back(static_cast<int>(k) + 1);
  }
  int lower = 0;
  for (int g = 1; g <= 5; ++g) {
    if (members[g].empty()) continue;
    if (lower > 0)
      for (int a : members[lower])
        for (int b : members[g]) p.precedences.push_back({a, b});
    lower = g;
  }
  return p;
}

}  // namespace trolleybot::skills
