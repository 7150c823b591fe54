#include "skills/tsp_pc_solver.h"

#include "common/option_table.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>

#include "common/errors.h"

namespace trolleybot::skills {

namespace {

/// Missing arcs cost this much inside the search, so that moves can remove them.
constexpr double kPenalty = 1e12;
constexpr double kEps = 1e-9;

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

/// The problem in the search's terms: an open path gets a dummy end node
/// (every arc into it costs 0), so that the first and last positions are fixed.
struct Instance {
  int n = 0;
  int start = 0, end = 0;
  bool dummy_end = false;
  std::vector<double> c;
  std::vector<std::vector<int>> pred, succ;
  double at(int i, int j) const { return c[static_cast<size_t>(i) * n + j]; }
};

Instance makeInstance(const SopProblem& p) {
  Instance in;
  in.dummy_end = p.end < 0;
  in.n = p.n + (in.dummy_end ? 1 : 0);
  in.start = p.start;
  in.end = in.dummy_end ? p.n : p.end;
  in.c.assign(static_cast<size_t>(in.n) * in.n, kPenalty);
  for (int i = 0; i < p.n; ++i)
    for (int j = 0; j < p.n; ++j) {
      const double v = p.at(i, j);
      in.c[static_cast<size_t>(i) * in.n + j] = std::isfinite(v) ? v : kPenalty;
    }
  if (in.dummy_end)
    for (int i = 0; i < p.n; ++i) in.c[static_cast<size_t>(i) * in.n + in.end] = 0.0;
  in.pred.assign(in.n, {});
  in.succ.assign(in.n, {});
  for (const auto& [a, b] : p.precedences) {
    in.succ[a].push_back(b);
    in.pred[b].push_back(a);
  }
  for (auto& v : in.pred) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  for (auto& v : in.succ) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return in;
}

double pathCost(const Instance& in, const std::vector<int>& seq) {
  double s = 0.0;
  for (size_t k = 0; k + 1 < seq.size(); ++k) s += in.at(seq[k], seq[k + 1]);
  return s;
}

/// Greedy construction: from the start, repeatedly go to the cheapest node
/// whose predecessors are all visited (with `rng`, to one of the `choices` cheapest).
std::vector<int> construct(const Instance& in, std::mt19937_64* rng, int choices) {
  std::vector<int> missing(in.n, 0);
  for (int x = 0; x < in.n; ++x) missing[x] = static_cast<int>(in.pred[x].size());
  std::vector<char> used(in.n, 0);
  std::vector<int> seq{in.start};
  used[in.start] = 1;
  for (int y : in.succ[in.start]) --missing[y];
  std::vector<std::pair<double, int>> cand;
  while (static_cast<int>(seq.size()) < in.n - 1) {
    cand.clear();
    const int cur = seq.back();
    for (int x = 0; x < in.n; ++x)
      if (!used[x] && x != in.end && missing[x] == 0) cand.push_back({in.at(cur, x), x});
    TROLLEYBOT_DEMAND(!cand.empty());  // the precedence DAG is acyclic (validated)
    int pick = 0;
    if (rng && choices > 1 && cand.size() > 1) {
      const int k = std::min<int>(choices, static_cast<int>(cand.size()));
      std::partial_sort(cand.begin(), cand.begin() + k, cand.end());
      pick = static_cast<int>((*rng)() % static_cast<uint64_t>(k));
    } else {
      pick = static_cast<int>(std::min_element(cand.begin(), cand.end()) - cand.begin());
    }
    const int x = cand[pick].second;
    seq.push_back(x);
    used[x] = 1;
    for (int y : in.succ[x]) --missing[y];
  }
  seq.push_back(in.end);
  return seq;
}

/// SOP-3-exchange local search with don't-look bits.
class LocalSearch {
 public:
  LocalSearch(const Instance& in, int max_segment)
      : in_(in),
        max_seg_(max_segment > 0 ? max_segment : in.n),
        words_((in.n + 63) / 64),
        succ_bits_(static_cast<size_t>(in.n) * words_, 0),
        pred_bits_(static_cast<size_t>(in.n) * words_, 0),
        acc_(words_, 0),
        mark_(in.n, 0),
        active_(in.n, 0) {
    // Direct successors and predecessors as bitsets: growing a segment ORs one
    // row in, and testing a node is one bit, whatever the precedence density.
    for (int x = 0; x < in.n; ++x) {
      for (int y : in.succ[x]) succ_bits_[static_cast<size_t>(x) * words_ + (y >> 6)] |= uint64_t{1} << (y & 63);
      for (int y : in.pred[x]) pred_bits_[static_cast<size_t>(x) * words_ + (y >> 6)] |= uint64_t{1} << (y & 63);
    }
  }

  void setTour(std::vector<int> seq) {
    seq_ = std::move(seq);
    pos_.assign(in_.n, 0);
    for (int k = 0; k < in_.n; ++k) pos_[seq_[k]] = k;
    cost_ = pathCost(in_, seq_);
  }
  const std::vector<int>& tour() const { return seq_; }
  double cost() const { return cost_; }
  /// Move evaluations so far (TspPcResult::work).
  int64_t evaluations() const { return evaluations_; }

  void activateAll() {
    queue_.clear();
    for (int k = 0; k < in_.n; ++k) activate(seq_[k]);
  }
  void activate(int x) {
    if (!active_[x]) {
      active_[x] = 1;
      queue_.push_back(x);
    }
  }

  /// Runs until no active node yields an improving move.
  void run() {
    while (!queue_.empty()) {
      const int x = queue_.back();
      queue_.pop_back();
      active_[x] = 0;
      const int p = pos_[x];
      if ((p >= 1 && improveFrom(p - 1)) || improveFrom(p) || improveReversal(p) || improveReversal(p + 1)) {
        activate(x);
      }
    }
  }

  /// A random feasible swap of two adjacent segments (a kick); false if none found.
  bool kick(std::mt19937_64& rng, int max_len) {
    const int n = in_.n;
    if (n < 5) return false;
    for (int attempt = 0; attempt < 50; ++attempt) {
      ++evaluations_;
      const int a = static_cast<int>(rng() % static_cast<uint64_t>(n - 3));
      const int b = a + 1 + static_cast<int>(rng() % static_cast<uint64_t>(max_len));
      const int c = b + 1 + static_cast<int>(rng() % static_cast<uint64_t>(max_len));
      if (c > n - 2) continue;
      ++stamp_;
      for (int k = a + 1; k <= b; ++k)
        for (int y : in_.succ[seq_[k]]) mark_[y] = stamp_;
      bool ok = true;
      for (int k = b + 1; k <= c && ok; ++k) ok = mark_[seq_[k]] != stamp_;
      if (!ok) continue;
      apply(a, b, c);
      return true;
    }
    return false;
  }

 private:
  double delta(int a, int b, int c) const {
    const auto& s = seq_;
    return in_.at(s[a], s[b + 1]) + in_.at(s[c], s[a + 1]) + in_.at(s[b], s[c + 1]) - in_.at(s[a], s[a + 1]) -
           in_.at(s[b], s[b + 1]) - in_.at(s[c], s[c + 1]);
  }

  /// Moves the segment [b+1..c] in front of [a+1..b].
  void apply(int a, int b, int c) {
    const int ends[6] = {seq_[a], seq_[a + 1], seq_[b], seq_[b + 1], seq_[c], seq_[c + 1]};
    cost_ += delta(a, b, c);
    std::rotate(seq_.begin() + a + 1, seq_.begin() + b + 1, seq_.begin() + c + 1);
    for (int k = a + 1; k <= c; ++k) pos_[seq_[k]] = k;
    for (int x : ends) activate(x);
  }

  bool inAcc(int y) const { return (acc_[y >> 6] >> (y & 63)) & 1u; }
  void clearAcc() { std::fill(acc_.begin(), acc_.end(), 0); }
  void orInto(const std::vector<uint64_t>& bits, int x) {
    const uint64_t* row = &bits[static_cast<size_t>(x) * words_];
    for (int w = 0; w < words_; ++w) acc_[w] |= row[w];
  }
  bool intersects(const std::vector<uint64_t>& bits, int x) const {
    const uint64_t* row = &bits[static_cast<size_t>(x) * words_];
    for (int w = 0; w < words_; ++w)
      if (acc_[w] & row[w]) return true;
    return false;
  }

  /// First improving exchange with anchor position a: left [a+1..b], right [b+1..c].
  bool improveFrom(int a) {
    const int n = in_.n;
    if (a < 0 || a > n - 3) return false;
    clearAcc();  // direct successors of the left segment
    for (int b = a + 1; b <= n - 3 && b - a <= max_seg_; ++b) {
      // Nodes that must follow a left node may not move in front of it.
      orInto(succ_bits_, seq_[b]);
      for (int c = b + 1; c <= n - 2 && c - b <= max_seg_; ++c) {
        if (inAcc(seq_[c])) break;
        ++evaluations_;
        if (delta(a, b, c) < -kEps) {
          apply(a, b, c);
          return true;
        }
      }
    }
    return false;
  }

  /// First improving reversal of a segment [i..j] that starts at position i.
  /// Valid for asymmetric costs: the delta includes every reversed arc. A
  /// segment may be reversed only when no precedence links two of its nodes.
  bool improveReversal(int i) {
    const int n = in_.n;
    if (i < 1 || i > n - 3) return false;
    const auto& s = seq_;
    clearAcc();  // the segment's nodes
    acc_[s[i] >> 6] |= uint64_t{1} << (s[i] & 63);
    double inner = 0.0;  // sum over the segment of c(reversed arc) - c(arc)
    const double before = in_.at(s[i - 1], s[i]);
    for (int j = i + 1; j <= n - 2 && j - i <= max_seg_; ++j) {
      if (intersects(pred_bits_, s[j])) break;
      ++evaluations_;
      acc_[s[j] >> 6] |= uint64_t{1} << (s[j] & 63);
      inner += in_.at(s[j], s[j - 1]) - in_.at(s[j - 1], s[j]);
      const double d = in_.at(s[i - 1], s[j]) + in_.at(s[i], s[j + 1]) - before - in_.at(s[j], s[j + 1]) + inner;
      if (d < -kEps) {
        const int ends[4] = {s[i - 1], s[i], s[j], s[j + 1]};
        cost_ += d;
        std::reverse(seq_.begin() + i, seq_.begin() + j + 1);
        for (int k = i; k <= j; ++k) pos_[seq_[k]] = k;
        for (int x : ends) activate(x);
        return true;
      }
    }
    return false;
  }

  const Instance& in_;
  int max_seg_;
  int words_;
  std::vector<uint64_t> succ_bits_, pred_bits_, acc_;
  std::vector<int> seq_, pos_;
  double cost_ = 0.0;
  std::vector<unsigned> mark_;
  unsigned stamp_ = 0;
  std::vector<char> active_;
  std::vector<int> queue_;
  int64_t evaluations_ = 0;
};

std::vector<int> stripDummy(const Instance& in, std::vector<int> seq) {
  if (in.dummy_end) seq.pop_back();
  return seq;
}

}  // namespace

const OptionTable<TspPcOptions>& tspPcOptionTable() {
  using O = TspPcOptions;
  static const auto t =
      OptionTable<O>()
          .integer("max_iterations", &O::max_iterations, -1, int64_t{1} << 40,
                   "kicks of the local search (-1: no limit, then time_limit bounds it)")
          .number("time_limit", &O::time_limit, 0.0, 1e6, "s", "a wall-clock budget (0: none; never in a mission)")
          .integer("exact_max_nodes", &O::exact_max_nodes, 0, 24, "Held-Karp up to this many nodes")
          .integer("max_segment", &O::max_segment, 0, 1 << 20, "longest segment in a 3-exchange (0: no limit)")
          .require([](const O& o) { return o.max_iterations >= 0 || o.time_limit > 0.0; },
                   "an unbounded search: give max_iterations >= 0 or a time_limit > 0");
  return t;
}

bool TspPcOptions::isValid(std::string* why) const { return tspPcOptionTable().check(*this, why); }

TspPcSolver::TspPcSolver(const TspPcOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("TspPcOptions", why);
}

TspPcResult TspPcSolver::solveExact(const SopProblem& p) {
  validateSop(p);
  const auto t0 = Clock::now();
  TspPcResult r;
  // Middle nodes: all but the start and a fixed end.
  std::vector<int> mid;
  for (int i = 0; i < p.n; ++i)
    if (i != p.start && i != p.end) mid.push_back(i);
  const int m = static_cast<int>(mid.size());
  if (m > 23) throw InputError(p.name.empty() ? "SOP problem" : p.name, "too large for the exact solver");
  std::vector<int> index(p.n, -1);
  for (int k = 0; k < m; ++k) index[mid[k]] = k;
  std::vector<uint32_t> need(m, 0);  // middle predecessors of each middle node
  for (const auto& [a, b] : p.precedences)
    if (index[a] >= 0 && index[b] >= 0) need[index[b]] |= 1u << index[a];
  auto arc = [&](int i, int j) {
    const double v = p.at(i, j);
    return std::isfinite(v) ? v : kNoArc;
  };
  const double inf = kNoArc;
  if (m == 0) {
    r.tour = {p.start};
    if (p.end >= 0) r.tour.push_back(p.end);
    r.cost = tourCost(p, r.tour);
    r.status = std::isfinite(r.cost) ? TspPcResult::Status::kOptimal : TspPcResult::Status::kInfeasible;
    if (!r.feasible()) r.reason = "the only arc from start to end is missing";
    return r;
  }
  const size_t states = (size_t{1} << m) * m;
  std::vector<double> dp(states, inf);
  std::vector<uint8_t> parent(states, 0xff);
  for (int j = 0; j < m; ++j)
    if (need[j] == 0) dp[(size_t{1} << j) * m + j] = arc(p.start, mid[j]);
  const uint32_t full = (m == 32) ? 0xffffffffu : ((1u << m) - 1u);
  r.work += static_cast<int64_t>(states);  // filling the table, and the scan over every state
  for (uint32_t S = 1; S <= full; ++S) {
    const double* row = &dp[static_cast<size_t>(S) * m];
    for (int i = 0; i < m; ++i) {
      if (!(S & (1u << i)) || !std::isfinite(row[i])) continue;
      r.work += m;  // the relaxations out of a reached state
      for (int j = 0; j < m; ++j) {
        if ((S & (1u << j)) || (need[j] & ~S)) continue;
        const double v = row[i] + arc(mid[i], mid[j]);
        const size_t t = static_cast<size_t>(S | (1u << j)) * m + j;
        if (v < dp[t]) {
          dp[t] = v;
          parent[t] = static_cast<uint8_t>(i);
        }
      }
    }
  }
  double best = inf;
  int last = -1;
  for (int i = 0; i < m; ++i) {
    const double v = dp[static_cast<size_t>(full) * m + i] + (p.end >= 0 ? arc(mid[i], p.end) : 0.0);
    if (v < best) {
      best = v;
      last = i;
    }
  }
  r.seconds = seconds(t0);
  if (last < 0) {
    r.status = TspPcResult::Status::kInfeasible;
    r.reason = "no order of the nodes satisfies the precedences with the available arcs";
    return r;
  }
  std::vector<int> rev;
  uint32_t S = full;
  for (int i = last; i != 0xff;) {
    rev.push_back(mid[i]);
    const int prev = parent[static_cast<size_t>(S) * m + i];
    S &= ~(1u << i);
    if (S == 0) break;
    i = prev;
  }
  r.tour = {p.start};
  r.tour.insert(r.tour.end(), rev.rbegin(), rev.rend());
  if (p.end >= 0) r.tour.push_back(p.end);
  r.cost = best;
  r.status = TspPcResult::Status::kOptimal;
  return r;
}

TspPcResult TspPcSolver::solve(const SopProblem& p, const std::vector<int>* warm_start) const {
  validateSop(p);
  if (p.n <= options_.exact_max_nodes) {
    TspPcResult exact = solveExact(p);
    if (warm_start && exact.feasible()) exact.reason = "solved exactly; warm start not needed";
    return exact;
  }
  const auto t0 = Clock::now();
  TspPcResult r;
  // A node that no arc enters (or, before a fixed end, leaves) makes every
  // order infeasible: say so at once instead of searching the whole budget.
  for (int x = 0; x < p.n; ++x) {
    bool in_arc = x == p.start, out_arc = x == p.end || p.end < 0;
    for (int i = 0; i < p.n && !(in_arc && out_arc); ++i) {
      if (i == x) continue;
      in_arc |= std::isfinite(p.at(i, x));
      out_arc |= std::isfinite(p.at(x, i));
    }
    if (!in_arc || !out_arc) {
      r.status = TspPcResult::Status::kInfeasible;
      r.reason = "node " + std::to_string(x) + (in_arc ? " cannot be left" : " cannot be entered") + ": every arc " +
                 (in_arc ? "out of" : "into") + " it is missing";
      r.seconds = seconds(t0);
      return r;
    }
  }
  const Instance in = makeInstance(p);
  std::mt19937_64 rng(options_.seed);
  LocalSearch ls(in, options_.max_segment);

  std::vector<int> initial;
  if (warm_start) {
    std::string why;
    if (isFeasibleTour(p, *warm_start, &why)) {
      initial = *warm_start;
      if (in.dummy_end) initial.push_back(in.end);
    } else {
      r.reason = "warm start ignored: " + why;
    }
  }
  if (initial.empty()) initial = construct(in, nullptr, 1);
  ls.setTour(initial);
  ls.activateAll();
  ls.run();
  std::vector<int> best = ls.tour();
  double best_cost = ls.cost();

  const int max_len = std::max(2, std::min(in.n / 10, 8));
  const int64_t restart_after = 30 + 2 * static_cast<int64_t>(in.n);
  int64_t since_improvement = 0;
  auto budget_left = [&]() {
    if (options_.max_iterations >= 0 && r.iterations >= options_.max_iterations) return false;
    // The clock is read only when a wall-clock budget was asked for.
    if (options_.time_limit > 0.0 && seconds(t0) >= options_.time_limit) return false;
    return true;
  };
  std::vector<int> current = best;
  double current_cost = best_cost;
  while (budget_left()) {
    ++r.iterations;
    const bool restart = since_improvement >= restart_after;
    if (restart) {
      // Stuck: continue from a randomized greedy tour, whatever its cost.
      ls.setTour(construct(in, &rng, 3));
      ls.activateAll();
      since_improvement = 0;
    } else {
      ls.setTour(current);
      const int kicks = 1 + static_cast<int>(rng() % 2);
      for (int k = 0; k < kicks; ++k) ls.kick(rng, max_len);
    }
    ls.run();
    if (ls.cost() < best_cost - kEps) {
      best = ls.tour();
      best_cost = ls.cost();
      since_improvement = 0;
    } else {
      ++since_improvement;
    }
    // Accept equal or better tours as the next starting point (plateau moves).
    if (restart || ls.cost() <= current_cost + kEps) {
      current = ls.tour();
      current_cost = ls.cost();
    }
  }
  r.seconds = seconds(t0);
  r.work = ls.evaluations() + r.iterations * in.n;  // and each iteration's tour copy and cost
  r.tour = stripDummy(in, best);
  r.cost = tourCost(p, r.tour);
  if (best_cost >= kPenalty || !std::isfinite(r.cost)) {
    r.status = TspPcResult::Status::kInfeasible;
    r.reason = "no feasible order found: every order found uses a missing arc";
    r.tour.clear();
    return r;
  }
  r.status = TspPcResult::Status::kFeasible;
  return r;
}

}  // namespace trolleybot::skills
