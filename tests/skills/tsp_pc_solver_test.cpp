#include "skills/tsp_pc_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

#include "common/errors.h"
#include "skills/testing/random_sop.h"
#include "skills/tsplib_sop.h"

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

/// The least cost any tour can have: the proven optimum, or the literature's
/// lower bound where the instance is open (best_known.tsv's third column).
std::map<std::string, double> lowerBounds() {
  std::map<std::string, double> out;
  std::ifstream f(kSop + "best_known.tsv");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string col;
    while (std::getline(ss, col, '\t')) cols.push_back(col);
    if (cols.size() < 2) continue;
    out[cols[0]] = std::stod(cols.size() >= 3 && !cols[2].empty() ? cols[2] : cols[1]);
  }
  return out;
}

/// Checks a tour against the raw TSPLIB file, independently of the solver's
/// reader and of its isFeasibleTour/tourCost: a permutation of 0..n-1 from
/// node 0 to node n-1, no node before one that must precede it (row j, column
/// i = -1: i before j), and the cost summed from the file's own numbers.
struct RawCheck {
  bool ok = false;
  std::string why;
  double cost = 0.0;
};
RawCheck checkAgainstFile(const std::string& path, const std::vector<int>& tour) {
  RawCheck out;
  std::ifstream f(path);
  std::string word;
  while (f >> word && word != "EDGE_WEIGHT_SECTION") {
  }
  size_t n = 0;
  f >> n;
  std::vector<long long> w(n * n);
  for (auto& x : w) f >> x;
  if (!f || n == 0) return {false, "cannot read " + path, 0.0};
  if (tour.size() != n)
    return {false, "the tour has " + std::to_string(tour.size()) + " nodes, not " + std::to_string(n), 0.0};
  std::vector<int> pos(n, -1);
  for (size_t k = 0; k < n; ++k) {
    const int v = tour[k];
    if (v < 0 || static_cast<size_t>(v) >= n || pos[v] >= 0) return {false, "not a permutation", 0.0};
    pos[v] = static_cast<int>(k);
  }
  if (tour.front() != 0 || tour.back() != static_cast<int>(n) - 1) return {false, "wrong start or end", 0.0};
  for (size_t j = 0; j < n; ++j)
    for (size_t i = 0; i < n; ++i)
      if (w[j * n + i] == -1 && pos[i] > pos[j])
        return {false, std::to_string(i + 1) + " must precede " + std::to_string(j + 1), 0.0};
  for (size_t k = 0; k + 1 < n; ++k) out.cost += static_cast<double>(w[static_cast<size_t>(tour[k]) * n + tour[k + 1]]);
  out.ok = true;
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
    const RawCheck check = checkAgainstFile(kSop + name + ".sop", r.tour);
    EXPECT_TRUE(check.ok) << name << ": " << check.why;
    EXPECT_DOUBLE_EQ(check.cost, best.at(name)) << name;
    EXPECT_DOUBLE_EQ(r.cost, best.at(name)) << name;
  }
}

TEST(TsplibSop, EveryReturnedTourIsFeasible) {
  const auto names = instances();
  if (names.empty()) GTEST_SKIP() << "no shared TSPLIB data";
  const auto bound = lowerBounds();
  TspPcOptions o;
  o.max_iterations = 30;  // a short run: this checks feasibility, not quality
  const TspPcSolver solver(o);
  for (const auto& name : names) {
    const SopProblem p = readTsplibSop(kSop + name + ".sop");
    const TspPcResult r = solver.solve(p);
    ASSERT_TRUE(r.feasible()) << name << ": " << r.reason;
    const RawCheck check = checkAgainstFile(kSop + name + ".sop", r.tour);
    EXPECT_TRUE(check.ok) << name << ": " << check.why;
    EXPECT_DOUBLE_EQ(r.cost, check.cost) << name;
    // No tour beats a proven optimum or a lower bound.
    EXPECT_GE(r.cost, bound.at(name) - 1e-9) << name;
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
    const SopProblem p =
        groupedTargetsProblem(testing::euclideanLikeCosts(m + 1, seed), testing::randomGroups(m, seed));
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
    // Reversed, the tour visits a higher group before a lower one: infeasible.
    const auto groups = testing::randomGroups(m, seed);
    ASSERT_NE(*std::min_element(groups.begin(), groups.end()), *std::max_element(groups.begin(), groups.end()));
    const TspPcResult ignored = TspPcSolver(o).solve(p, &bad);
    EXPECT_TRUE(ignored.feasible());
    EXPECT_NE(ignored.reason.find("warm start ignored"), std::string::npos) << ignored.reason;
  }
}

TEST(TspPcSolver, TheDefaultBudgetIsAKickCountNotAClock) {
  // A mission's choices may not depend on the machine's load: by default the
  // search stops after a fixed number of kicks and never reads the clock.
  const TspPcOptions defaults;
  EXPECT_GE(defaults.max_iterations, 0);
  EXPECT_EQ(defaults.time_limit, 0.0);
  const SopProblem p = groupedTargetsProblem(testing::euclideanLikeCosts(61, 4), testing::randomGroups(60, 4));
  const TspPcResult a = TspPcSolver().solve(p), b = TspPcSolver().solve(p);
  EXPECT_EQ(a.iterations, defaults.max_iterations);
  EXPECT_EQ(a.tour, b.tour);
  TspPcOptions unbounded;
  unbounded.max_iterations = -1;
  EXPECT_THROW(TspPcSolver{unbounded}, InputError);
}

TEST(TspPcSolver, SameSeedSameTour) {
  const SopProblem p = groupedTargetsProblem(testing::euclideanLikeCosts(51, 9), testing::randomGroups(50, 9));
  TspPcOptions o;
  o.max_iterations = 300;
  o.time_limit = 0.0;
  EXPECT_EQ(TspPcSolver(o).solve(p).tour, TspPcSolver(o).solve(p).tour);
}

TEST(TspPcSolver, CountsItsWorkTheSameWayEveryTime) {
  // A mission charges a solve to simulated time by its work count: more
  // kicks count more, the same solve counts the same, and the exact solver
  // counts at least one unit per state of its table.
  const SopProblem p = groupedTargetsProblem(testing::euclideanLikeCosts(41, 3), testing::randomGroups(40, 3));
  TspPcOptions few, many;
  few.max_iterations = 30;
  many.max_iterations = 300;
  const TspPcResult a = TspPcSolver(few).solve(p), a2 = TspPcSolver(few).solve(p), b = TspPcSolver(many).solve(p);
  EXPECT_GT(a.work, 30 * 41);
  EXPECT_EQ(a.work, a2.work);
  EXPECT_GT(b.work, 5 * a.work);
  const SopProblem small = groupedTargetsProblem(testing::euclideanLikeCosts(13, 3), testing::randomGroups(12, 3));
  const TspPcResult exact = TspPcSolver().solve(small);
  ASSERT_TRUE(exact.provenOptimal());
  EXPECT_GE(exact.work, (int64_t{1} << 12) * 12);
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
  const std::string head =
      "NAME: t\nTYPE: SOP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n";
  expect("NAME: t\nTYPE: TSP\n", "bad.sop:2");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 0 0\n-1 0 0\n-1 -1\nEOF\n", "expected 10");
  expect(head + "EDGE_WEIGHT_SECTION\n4\n0 0 0\n-1 0 0\n-1 -1 0\nEOF\n", "expected the dimension 3");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 x 0\n-1 0 0\n-1 -1 0\nEOF\n", "bad.sop:8");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 0 0\n-1 0 -5\n-1 -1 0\nEOF\n", "negative");
  expect("TYPE: SOP\nDIMENSION: 3\nFOO: 1\n", "bad.sop:3: unknown TSPLIB keyword 'FOO'");
  EXPECT_THROW(readTsplibSop("/nonexistent.sop"), InputError);
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 99999999999999999999 0\n-1 0 0\n-1 -1 0\nEOF\n",
         "bad.sop:8: the weight 99999999999999999999 does not fit in 64 bits");
  expect(head + "EDGE_WEIGHT_SECTION\n3\n0 9000000000000000000 0\n-1 0 0\n-1 -1 0\nEOF\n", "too large");
  expect("NAME: t\nTYPE: SOP\nDIMENSION: 100000000\n", "bad.sop:3: DIMENSION 100000000 is beyond");
  // A precedence cycle names the file (not the NAME: field).
  expect(
      "NAME: cyc\nTYPE: SOP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n4\n0 1 1 1\n-1 0 -1 1\n-1 -1 0 1\n-1 -1 -1 0\nEOF\n",
      "bad.sop: cyclic");
  try {
    readTsplibSop(std::filesystem::temp_directory_path().string());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  // A valid 3-node file: 1 -> 2 -> 3.
  const SopProblem ok = parseTsplibSop(head + "EDGE_WEIGHT_SECTION\n3\n0 4 9\n-1 0 5\n-1 -1 0\nEOF\n", "ok.sop");
  EXPECT_EQ(TspPcSolver().solve(ok).cost, 9.0);
}

}  // namespace
}  // namespace trolleybot::skills
