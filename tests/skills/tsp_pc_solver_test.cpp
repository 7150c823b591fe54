#include "skills/tsp_pc_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>

#include "common/errors.h"
#include "skills/tsplib_sop.h"
#include "tsp_test_util.h"

namespace trolleybot::skills {
namespace {

const std::string kSop = std::string(TROLLEYBOT_SHARED_DATA) + "/tsplib-sop/";

std::map<std::string, double> bestKnown() {
  std::map<std::string, double> out;
  std::ifstream f(kSop + "best_known.tsv");
  std::string name, best, line;
  std::getline(f, line);
  while (f >> name >> best) {
    out[name] = std::stod(best);
    std::getline(f, line);
  }
  return out;
}

std::vector<std::string> instances() {
  std::vector<std::string> out;
  if (!std::filesystem::exists(kSop)) return out;
  for (const auto& e : std::filesystem::directory_iterator(kSop))
    if (e.path().extension() == ".sop") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// Exhaustive search over all orders (for n <= 9).
double bruteForce(const SopProblem& p) {
  std::vector<int> mid;
  for (int i = 0; i < p.n; ++i)
    if (i != p.start && i != p.end) mid.push_back(i);
  double best = kNoArc;
  do {
    std::vector<int> t{p.start};
    t.insert(t.end(), mid.begin(), mid.end());
    if (p.end >= 0) t.push_back(p.end);
    if (isFeasibleTour(p, t)) best = std::min(best, tourCost(p, t));
  } while (std::next_permutation(mid.begin(), mid.end()));
  return best;
}

SopProblem randomProblem(int n, uint64_t seed, bool fixed_end, int precedences) {
  SopProblem p;
  p.n = n;
  p.cost = testing::euclideanLikeCosts(n, seed);
  p.end = fixed_end ? n - 1 : -1;
  std::mt19937_64 rng(seed * 7 + 1);
  // Precedences follow a hidden random order, so they are acyclic.
  std::vector<int> order;
  for (int i = 1; i < n - (fixed_end ? 1 : 0); ++i) order.push_back(i);
  std::shuffle(order.begin(), order.end(), rng);
  for (int k = 0; k < precedences; ++k) {
    const size_t a = rng() % order.size(), b = rng() % order.size();
    if (a < b) p.precedences.push_back({order[a], order[b]});
  }
  return p;
}

TEST(TspPcExact, MatchesBruteForceOnRandomSmallInstances) {
  for (uint64_t seed = 1; seed <= 24; ++seed) {
    const int n = 6 + static_cast<int>(seed % 4);
    const bool fixed_end = seed % 2 == 0;
    const int prec = (seed % 3) * 3;
    const SopProblem p = randomProblem(n, seed, fixed_end, prec);
    const TspPcResult r = TspPcSolver::solveExact(p);
    ASSERT_TRUE(r.provenOptimal()) << "seed " << seed;
    EXPECT_TRUE(isFeasibleTour(p, r.tour));
    EXPECT_DOUBLE_EQ(r.cost, tourCost(p, r.tour));
    EXPECT_DOUBLE_EQ(r.cost, bruteForce(p)) << "seed " << seed << " n " << n << " precedences " << prec;
  }
}

TEST(TspPcHeuristic, FindsTheOptimumOfMediumRandomInstancesItCanProve) {
  // n = 14..16: the exact solver gives the optimum, the heuristic must reach it.
  TspPcOptions o;
  o.exact_max_nodes = 0;  // force the heuristic
  o.max_iterations = 3000;
  o.time_limit = 0.0;
  const TspPcSolver heuristic(o);
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const SopProblem p = randomProblem(14 + static_cast<int>(seed % 3), seed, seed % 2 == 0, 8);
    const TspPcResult exact = TspPcSolver::solveExact(p);
    const TspPcResult r = heuristic.solve(p);
    ASSERT_TRUE(r.feasible());
    EXPECT_TRUE(isFeasibleTour(p, r.tour));
    EXPECT_NEAR(r.cost, exact.cost, 1e-9) << "seed " << seed;
  }
}

TEST(TsplibSop, ReadsAllInstances) {
  const auto names = instances();
  if (names.empty()) GTEST_SKIP() << "no shared TSPLIB data";
  EXPECT_EQ(names.size(), 41u);
  const auto best = bestKnown();
  for (const auto& name : names) {
    const SopProblem p = readTsplibSop(kSop + name + ".sop");
    EXPECT_EQ(p.start, 0);
    EXPECT_EQ(p.end, p.n - 1);
    EXPECT_GT(p.n, 8) << name;
    EXPECT_EQ(best.count(name), 1u) << name;
    // Node 1 precedes every node: no arc leads back into it.
    for (int j = 1; j < p.n; ++j) EXPECT_FALSE(std::isfinite(p.at(j, 0))) << name;
  }
  const SopProblem esc07 = readTsplibSop(kSop + "ESC07.sop");
  EXPECT_EQ(esc07.n, 9);
  EXPECT_DOUBLE_EQ(esc07.at(1, 2), 100.0);  // row 2, column 3
  EXPECT_FALSE(std::isfinite(esc07.at(1, 0)));
}

TEST(TsplibSop, SmallInstancesAreProvenOptimal) {
  if (instances().empty()) GTEST_SKIP() << "no shared TSPLIB data";
  const auto best = bestKnown();
  const TspPcSolver solver;
  for (const char* name : {"ESC07", "ESC11", "ESC12", "br17.10", "br17.12"}) {
    const SopProblem p = readTsplibSop(kSop + name + ".sop");
    ASSERT_LE(p.n, 20);
    const TspPcResult r = solver.solve(p);
    EXPECT_TRUE(r.provenOptimal()) << name;
    EXPECT_TRUE(isFeasibleTour(p, r.tour)) << name;
    EXPECT_DOUBLE_EQ(r.cost, best.at(name)) << name;
  }
}

TEST(TsplibSop, EveryReturnedTourIsFeasible) {
  const auto names = instances();
  if (names.empty()) GTEST_SKIP() << "no shared TSPLIB data";
  const auto best = bestKnown();
  TspPcOptions o;
  o.max_iterations = 30;  // a short run: this checks feasibility, not quality
  o.time_limit = 0.0;
  const TspPcSolver solver(o);
  for (const auto& name : names) {
    const SopProblem p = readTsplibSop(kSop + name + ".sop");
    const TspPcResult r = solver.solve(p);
    ASSERT_TRUE(r.feasible()) << name << ": " << r.reason;
    std::string why;
    EXPECT_TRUE(isFeasibleTour(p, r.tour, &why)) << name << ": " << why;
    EXPECT_DOUBLE_EQ(r.cost, tourCost(p, r.tour)) << name;
    // No tour beats a proven optimum or lower bound.
    EXPECT_GE(r.cost, 0.9 * best.at(name)) << name;
  }
}

TEST(TspPcGroups, EveryLowerGroupComesFirstAndTheWayBackIsFree) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const int m = 30;
    const auto groups = testing::randomGroups(m, seed);
    const SopProblem p = groupedTargetsProblem(testing::euclideanLikeCosts(m + 1, seed), groups);
    for (int i = 1; i <= m; ++i) EXPECT_DOUBLE_EQ(p.at(i, 0), 0.0);
    TspPcOptions o;
    o.max_iterations = 200;
    o.time_limit = 0.0;
    const TspPcResult r = TspPcSolver(o).solve(p);
    ASSERT_TRUE(r.feasible());
    ASSERT_EQ(r.tour.size(), static_cast<size_t>(m + 1));
    EXPECT_EQ(r.tour[0], 0);
    for (size_t k = 2; k < r.tour.size(); ++k) {
      EXPECT_LE(groups[r.tour[k - 1] - 1], groups[r.tour[k] - 1]) << "seed " << seed << " at " << k;
    }
    // Open path: the cost is the sum of the arcs walked, nothing for returning.
    double walked = 0.0;
    for (size_t k = 0; k + 1 < r.tour.size(); ++k) walked += p.at(r.tour[k], r.tour[k + 1]);
    EXPECT_DOUBLE_EQ(r.cost, walked);
  }
}

TEST(TspPcGroups, OpenPathEndsWhereItIsCheapest) {
  // Robot at 0; targets on a line at 10, 20, 30 (symmetric distance costs).
  // Closed, the order would not matter; open, the best path is 0-1-2-3 (30).
  const std::vector<double> x{0, 10, 20, 30};
  std::vector<double> c(16);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) c[i * 4 + j] = std::abs(x[i] - x[j]);
  const SopProblem p = groupedTargetsProblem(c, {4, 4, 4});
  const TspPcResult r = TspPcSolver().solve(p);
  EXPECT_EQ(r.tour, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_DOUBLE_EQ(r.cost, 30.0);
  // Putting the far target in T1 forces the robot there first: 30 + 20 + 10.
  const TspPcResult g = TspPcSolver().solve(groupedTargetsProblem(c, {4, 4, 1}));
  EXPECT_EQ(g.tour, (std::vector<int>{0, 3, 2, 1}));
  EXPECT_DOUBLE_EQ(g.cost, 50.0);
}

TEST(TspPcWarmStart, NeverWorseThanTheStartingTour) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const int m = 60;
    const SopProblem p = groupedTargetsProblem(testing::euclideanLikeCosts(m + 1, seed), testing::randomGroups(m, seed));
    TspPcOptions o;
    o.max_iterations = 50;
    o.time_limit = 0.0;
    const TspPcResult first = TspPcSolver(o).solve(p);
    ASSERT_TRUE(first.feasible());
    o.seed = seed + 100;
    o.max_iterations = 0;
    const TspPcResult again = TspPcSolver(o).solve(p, &first.tour);
    EXPECT_LE(again.cost, first.cost + 1e-9);
    EXPECT_TRUE(again.reason.empty()) << again.reason;
    // An infeasible warm start is ignored, with a reason.
    std::vector<int> bad = first.tour;
    std::swap(bad[1], bad[2]);
    std::reverse(bad.begin() + 1, bad.end());
    const TspPcResult ignored = TspPcSolver(o).solve(p, &bad);
    EXPECT_TRUE(ignored.feasible());
    if (!isFeasibleTour(p, bad)) {
      EXPECT_NE(ignored.reason.find("warm start ignored"), std::string::npos);
    }
  }
}

TEST(TspPcSolver, SameSeedSameTour) {
  const SopProblem p = groupedTargetsProblem(testing::euclideanLikeCosts(51, 9), testing::randomGroups(50, 9));
  TspPcOptions o;
  o.max_iterations = 300;
  o.time_limit = 0.0;
  EXPECT_EQ(TspPcSolver(o).solve(p).tour, TspPcSolver(o).solve(p).tour);
}

TEST(TspPcErrors, CyclicPrecedenceIsAnInputError) {
  SopProblem p = randomProblem(6, 1, false, 0);
  p.precedences = {{1, 2}, {2, 3}, {3, 1}};
  try {
    TspPcSolver().solve(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cyclic"), std::string::npos) << e.what();
  }
}

TEST(TspPcErrors, MalformedProblemsAreInputErrors) {
  SopProblem p = randomProblem(6, 1, false, 0);
  SopProblem wrong_size = p;
  wrong_size.cost.pop_back();
  EXPECT_THROW(TspPcSolver().solve(wrong_size), InputError);
  SopProblem nan = p;
  nan.cost[7] = std::nan("");
  EXPECT_THROW(TspPcSolver().solve(nan), InputError);
  SopProblem negative = p;
  negative.cost[7] = -3.0;
  EXPECT_THROW(TspPcSolver().solve(negative), InputError);
  SopProblem range = p;
  range.precedences = {{1, 9}};
  EXPECT_THROW(TspPcSolver().solve(range), InputError);
  SopProblem before_start = p;
  before_start.precedences = {{2, 0}};
  EXPECT_THROW(TspPcSolver().solve(before_start), InputError);
  TspPcOptions bad;
  bad.exact_max_nodes = 40;
  EXPECT_THROW(TspPcSolver{bad}, InputError);
}

TEST(TspPcErrors, DisconnectedCostsAreReportedInfeasibleNotAsAWrongTour) {
  for (int n : {8, 40}) {  // the exact and the heuristic path
    SopProblem p = randomProblem(n, 3, true, 0);
    // Node 2 can be entered from nowhere.
    for (int i = 0; i < n; ++i) p.cost[static_cast<size_t>(i) * n + 2] = kNoArc;
    const TspPcResult r = TspPcSolver().solve(p);
    EXPECT_EQ(r.status, TspPcResult::Status::kInfeasible) << "n " << n;
    EXPECT_TRUE(r.tour.empty());
    EXPECT_FALSE(r.reason.empty());
  }
}

TEST(TsplibSop, MalformedFilesNameTheLine) {
  auto expect = [](const std::string& text, const std::string& fragment) {
    try {
      parseTsplibSop(text, "bad.sop");
      ADD_FAILURE() << "expected an error containing '" << fragment << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string head = "NAME: t\nTYPE: SOP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n";
  expect("NAME: t\nTYPE: TSP\n", "bad.sop:2");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 0 0\n-1 0 0\n-1 -1\nEOF\n", "expected 10");
  expect(head + "EDGE_WEIGHT_SECTION\n4\n0 0 0\n-1 0 0\n-1 -1 0\nEOF\n", "expected the dimension 3");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 x 0\n-1 0 0\n-1 -1 0\nEOF\n", "bad.sop:8");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 0 0\n-1 0 -5\n-1 -1 0\nEOF\n", "negative");
  expect("TYPE: SOP\nDIMENSION: 3\nFOO: 1\n", "bad.sop:3: unknown TSPLIB keyword 'FOO'");
  EXPECT_THROW(readTsplibSop("/nonexistent.sop"), InputError);
  // A valid 3-node file: 1 -> 2 -> 3.
  const SopProblem ok = parseTsplibSop(head + "EDGE_WEIGHT_SECTION\n3\n0 4 9\n-1 0 5\n-1 -1 0\nEOF\n", "ok.sop");
  EXPECT_EQ(TspPcSolver().solve(ok).cost, 9.0);
}

}  // namespace
}  // namespace trolleybot::skills
