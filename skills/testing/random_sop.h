#pragma once
// Random SOP instances shaped like the mission's target-selection problem,
// for solver tests and benchmarks (part of the skills test fixtures).

#include <cmath>
#include <random>

#include "skills/sop_problem.h"

namespace trolleybot::skills::testing {

/// Points in a 40 m x 40 m square; cost i->j is the distance plus a direction-
/// dependent term (asymmetric, like paths through one-way clutter).
inline std::vector<double> euclideanLikeCosts(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 40.0);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  std::vector<double> c(static_cast<size_t>(n) * n, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) {
        const double d = std::hypot(x[i] - x[j], y[i] - y[j]);
        c[static_cast<size_t>(i) * n + j] = std::round(10.0 * (1.15 * d + 0.1 * d * (x[j] > x[i] ? 1.0 : 0.0)));
      }
  return c;
}

/// Groups 1..4 for m targets (T1 small: proposals; the rest frontiers).
inline std::vector<int> randomGroups(int m, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> g(m);
  for (int k = 0; k < m; ++k) {
    const double r = std::uniform_real_distribution<double>(0, 1)(rng);
    g[k] = r < 0.1 ? 1 : r < 0.35 ? 2 : r < 0.7 ? 3 : 4;
  }
  return g;
}

}  // namespace trolleybot::skills::testing
