#include "skills/planning/hybrid_astar.h"

#include "skills/target_options.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "common/errors.h"

namespace trolleybot::skills {

namespace ob = ompl::base;

namespace {
// 8-connected grid neighbours, the 4 axis ones first.
constexpr int kDx8[8] = {1, -1, 0, 0, 1, 1, -1, -1}, kDy8[8] = {0, 0, 1, -1, 1, -1, 1, -1};
}  // namespace

const char* toString(PlanResult::Status s) {
  switch (s) {
    case PlanResult::Status::kFound: return "found";
    case PlanResult::Status::kNoPath: return "no_path";
    case PlanResult::Status::kBudgetExhausted: return "budget_exhausted";
    case PlanResult::Status::kStartBlocked: return "start_blocked";
    case PlanResult::Status::kGoalBlocked: return "goal_blocked";
  }
  return "?";
}

bool HybridAStarOptions::isValid(std::string* why) const {
  // The option table is the one range check (skills/target_options.cpp).
  return skillsPlanningOptionTable().check(*this, why);
}

namespace {

double wrap(double a) {
  // Angles here are never more than a few turns off: cheaper than atan2.
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

/// Drives the bicycle along an arc of length `s` (negative: backwards) with
/// curvature `kappa` from `p`.
Pose2 drive(const Pose2& p, double kappa, double s) {
  if (std::abs(kappa) < 1e-9) return {p.x + s * std::cos(p.yaw), p.y + s * std::sin(p.yaw), p.yaw};
  const double yaw = p.yaw + kappa * s;
  return {p.x + (std::sin(yaw) - std::sin(p.yaw)) / kappa, p.y - (std::cos(yaw) - std::cos(p.yaw)) / kappa, wrap(yaw)};
}

struct Node {
  Pose2 pose;
  double g = 0.0;
  int parent = -1;
  int direction = 1;   ///< +1 forward, -1 reverse, into this node
  double steer = 0.0;  ///< steering angle used into this node
};

}  // namespace

struct HybridAStar::Impl {
  std::shared_ptr<ob::StateSpace> analytic_space;  // Reeds–Shepp or Dubins, at the minimum turning radius
  std::shared_ptr<ob::ReedsSheppStateSpace> rs;
  std::shared_ptr<ob::DubinsStateSpace> dubins;
  /// The curve's pose at fraction t of it; `first` computes it (then reused).
  void interpolate(const ob::State* from, const ob::State* to, double t, bool* first, ob::State* out) {
    if (rs)
      rs->interpolate(from, to, t, *first, rs_path, out);
    else
      dubins->interpolate(from, to, t, *first, dubins_path, out);
  }
  ob::ReedsSheppStateSpace::ReedsSheppPath rs_path;
  ob::DubinsStateSpace::DubinsPath dubins_path;
  // 2D heuristic grid (cells of xy_resolution): which cells the rear axle
  // may be in at all, for the obstacle-aware Dijkstra.
  int hw = 0, hh = 0;
  Vec2 origin{0.0, 0.0};
  double res = 0.2;
  std::vector<uint8_t> passable;
  double axle_edge = 0.0;  ///< [m] from the rear axle to the footprint's nearest edge
  /// Whether some point of cell (x, y) is `need` from everything: the
  /// largest clearance over a 4 x 4 sample of the cell plus half a sample's
  /// diagonal (the field is 1-Lipschitz).
  bool reaches(const DistanceField& field, int x, int y, double need) const {
    constexpr int kSub = 4;
    const double sub = res / kSub, slack = 0.5 * sub * std::sqrt(2.0);
    double best = 0.0;
    for (int j = 0; j < kSub && best + slack < need; ++j)
      for (int i = 0; i < kSub && best + slack < need; ++i)
        best = std::max(best, field.clearance(origin + Vec2(x * res + (i + 0.5) * sub, y * res + (j + 0.5) * sub)));
    return best + slack >= need;
  }
};

HybridAStar::HybridAStar(const OccupancyGrid2D& grid, const VehicleGeometry& vehicle, const HybridAStarOptions& options)
    : vehicle_(vehicle), options_(options), impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("hybrid A* options", why);
  if (!vehicle_.isValid(&why)) throw InputError("vehicle geometry", why);
  if (grid.width <= 0 || grid.height <= 0 || grid.cells.size() != static_cast<size_t>(grid.width) * grid.height)
    throw InputError("planner grid", "the occupancy grid is empty or its cells do not match its size");
  field_ = DistanceField(grid, options_.unknown_blocks);
  circles_ = CoveringCircles::of(vehicle_);
  // Paths use steer_fraction of the steering limit (their turning radius is
  // larger than the vehicle's smallest).
  planning_steer_ = vehicle_.max_steer * options_.steer_fraction;
  const double radius = vehicle_.wheelbase / std::tan(planning_steer_);
  if (options_.allow_reverse) {
    impl_->rs = std::make_shared<ob::ReedsSheppStateSpace>(radius);
    impl_->analytic_space = impl_->rs;
  } else {
    impl_->dubins = std::make_shared<ob::DubinsStateSpace>(radius);
    impl_->analytic_space = impl_->dubins;
  }
  // Which cells the rear axle may be in at all, for the 2D heuristic: it
  // is min(half width, overhangs) inside the footprint's edge, so a
  // footprint that keeps the margin has it that much plus the margin from
  // anything; and it may stand anywhere in its cell, so a cell counts when
  // some point of it may be that far (Impl::reaches). The Dijkstra over
  // these cells is a lower bound on any feasible path. (Without the margin and with a whole cell's slack the
  // mask passed 0.22 m gaps; on a terminal map they drew the search into a
  // hall's pillars and furniture until its budget ran out.)
  Impl& im = *impl_;
  im.res = options_.xy_resolution;
  im.origin = grid.origin;
  im.hw = std::max(1, static_cast<int>(std::ceil(grid.width * grid.resolution / im.res)));
  im.hh = std::max(1, static_cast<int>(std::ceil(grid.height * grid.resolution / im.res)));
  im.axle_edge =
      std::min({vehicle_.width / 2, std::max(0.0, vehicle_.rear_overhang), std::max(0.0, vehicle_.front_overhang)});
  const double axle_clearance = im.axle_edge + options_.clearance_margin;
  im.passable.assign(static_cast<size_t>(im.hw) * im.hh, 0);
  for (int y = 0; y < im.hh; ++y)
    for (int x = 0; x < im.hw; ++x)
      im.passable[static_cast<size_t>(y) * im.hw + x] = im.reaches(field_, x, y, axle_clearance);
}

HybridAStar::~HybridAStar() = default;
HybridAStar::HybridAStar(HybridAStar&&) noexcept = default;

double HybridAStar::footprintClearance(const Pose2& pose) const {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  double worst = std::numeric_limits<double>::infinity();
  for (double off : circles_.offsets)
    worst = std::min(worst, field_.clearance({pose.x + off * c, pose.y + off * s}) - circles_.radius);
  return worst;
}

double HybridAStar::bodyClearance(const Pose2& pose, double inset) const {
  const double x0 = -vehicle_.rear_overhang + inset, x1 = vehicle_.front_overhang - inset,
               hw = vehicle_.width / 2 - inset;
  const Vec2 corners[4] = {{x0, -hw}, {x1, -hw}, {x1, hw}, {x0, hw}};
  double worst = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const Vec2 a = corners[k], b = corners[(k + 1) % 4];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
    for (int i = 0; i < n; ++i) worst = std::min(worst, field_.clearance(pose.transform(a + (b - a) * i / n)));
  }
  return worst;
}

namespace {

/// Adds a search's expansions to its meter as it goes (every 64) and when it returns.
struct MeterFlush {
  WorkMeter* meter;
  const int64_t* count;
  int64_t flushed = 0;
  void flush() {
    if (meter && *count > flushed) {
      meter->add(*count - flushed);
      flushed = *count;
    }
  }
  ~MeterFlush() { flush(); }
};

}  // namespace

PlanResult HybridAStar::plan(const Pose2& start, const Pose2& goal_in, bool any_heading, WorkMeter* meter) const {
  PlanResult r;
  MeterFlush metered{meter, &r.expansions};
  Pose2 goal = goal_in;
  Impl& im = *impl_;
  const double margin = options_.clearance_margin;
  // The search's check, circle by circle, stopping at the first that fails:
  // the nearest cell's bound decides unless it falls within one cell
  // diagonal of the need, where the exact (interpolated) clearance decides.
  const double need = margin + circles_.radius, band = 1.4143 * field_.resolution();
  auto circles_free = [&](const Pose2& p) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (double off : circles_.offsets) {
      const Vec2 q(p.x + off * c, p.y + off * s);
      const double lower = field_.clearanceLowerBound(q);
      if (lower >= need) continue;
      if (lower + band < need || field_.clearance(q) < need) return false;
    }
    return true;
  };
  // Escaping a start the circles call blocked (options_.escape_blocked_start):
  // the circles no nearer to anything than at the start (or than touching,
  // when they are clear there), the body itself clear.
  double escape_floor = std::numeric_limits<double>::infinity(), body_floor = options_.escape_margin;
  const double inset = 0.5 * field_.resolution();
  if (options_.escape_blocked_start && start.isFinite() && !circles_free(start) && bodyClearance(start, inset) > 0.0) {
    // Circles inside the margin but clear (blocked by the margin only) may
    // come as near as touching: a car turning away from a wall swings its
    // rear in by millimetres, and "no nearer" kept it along the wall (the
    // body's rectangle keeps body_floor all the same).
    escape_floor = std::min(footprintClearance(start), 0.0) - 1e-9;
    body_floor = std::min(options_.escape_margin, bodyClearance(start) - 1e-9);
  }
  const bool escaping = std::isfinite(escape_floor);
  auto free = [&](const Pose2& p) {
    if (circles_free(p)) return true;
    return escaping && (p.position() - start.position()).norm() <= options_.escape_radius &&
           footprintClearance(p) >= escape_floor && bodyClearance(p) >= body_floor && bodyClearance(p, inset) > 0.0;
  };
  if (!start.isFinite() || !goal.isFinite()) {
    r.reason = "the start or the goal is not a finite pose";
    return r;
  }
  auto outside = [&](const Pose2& p) {
    const Vec2 lo = field_.origin(), hi = lo + field_.resolution() * Vec2(field_.width(), field_.height());
    return p.x < lo.x() || p.y < lo.y() || p.x >= hi.x() || p.y >= hi.y();
  };
  for (const auto& [pose, what, status] : {std::tuple{start, "start", PlanResult::Status::kStartBlocked},
                                           std::tuple{goal, "goal", PlanResult::Status::kGoalBlocked}})
    if (outside(pose)) {
      r.status = status;
      r.reason = std::string("the ") + what + " (" + std::to_string(pose.x) + ", " + std::to_string(pose.y) +
                 ") lies outside the map";
      return r;
    }
  if (!free(start)) {
    r.status = PlanResult::Status::kStartBlocked;
    r.reason = "the footprint at the start is " + std::to_string(footprintClearance(start)) +
               " m from an obstacle, less than the margin " + std::to_string(margin) + " m";
    return r;
  }
  if (any_heading && goal.isFinite() && !circles_free(goal)) {
    // A position goal: any heading whose footprint fits there.
    for (int k = 1; k < 16; ++k) {
      const int j = (k % 2 == 1) ? (k + 1) / 2 : -k / 2;
      const Pose2 g{goal.x, goal.y, wrap(goal_in.yaw + j * M_PI / 8)};
      if (circles_free(g)) {
        goal = g;
        break;
      }
    }
  }
  if (!circles_free(goal)) {
    r.status = PlanResult::Status::kGoalBlocked;
    r.reason = "the footprint at the goal is " + std::to_string(footprintClearance(goal)) +
               " m from an obstacle, less than the margin " + std::to_string(margin) + " m";
    return r;
  }

  // Obstacle-aware 2D distance to the goal (8-connected Dijkstra).
  auto cellOf = [&](const Vec2& p, int* x, int* y) {
    *x = static_cast<int>(std::floor((p.x() - im.origin.x()) / im.res));
    *y = static_cast<int>(std::floor((p.y() - im.origin.y()) / im.res));
    return *x >= 0 && *y >= 0 && *x < im.hw && *y < im.hh;
  };
  const double inf = std::numeric_limits<double>::infinity();
  // Escaping, the axle may be nearer to things within escape_radius of the
  // start than the mask allows: its body's rectangle (or the rectangle
  // shrunk by `inset`) is clear by body_floor (or by anything), so the axle
  // is that much farther than min(half width, overhangs) (less `inset`).
  // Those cells are opened for this plan, so that the start's own cells
  // join the corridor (with the full margin's mask they need not: the
  // escape plan then found "no corridor" from a start beside a wall).
  std::vector<uint8_t> escape_mask;
  const std::vector<uint8_t>* passable = &im.passable;
  if (escaping) {
    escape_mask = im.passable;
    const double need_axle = std::max(im.axle_edge + body_floor, im.axle_edge - inset);
    const double reach = options_.escape_radius + im.res;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    cellOf(start.position() - Vec2(reach, reach), &x0, &y0);
    cellOf(start.position() + Vec2(reach, reach), &x1, &y1);
    for (int y = std::max(0, y0); y <= std::min(im.hh - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(im.hw - 1, x1); ++x) {
        const size_t i = static_cast<size_t>(y) * im.hw + x;
        const Vec2 centre = im.origin + Vec2((x + 0.5) * im.res, (y + 0.5) * im.res);
        if (!escape_mask[i] && (centre - start.position()).norm() <= options_.escape_radius + 0.75 * im.res)
          escape_mask[i] = im.reaches(field_, x, y, need_axle);
      }
    passable = &escape_mask;
  }
  std::vector<double> h2d(im.passable.size(), inf);
  int64_t goal_corridor = 0;  // cells joined to the goal's
  {
    int gx = 0, gy = 0;
    cellOf(goal.position(), &gx, &gy);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
    const int gi = gy * im.hw + gx;
    h2d[gi] = 0.0;
    q.push({0.0, gi});
    while (!q.empty()) {
      const auto [d, i] = q.top();
      q.pop();
      if (d > h2d[i]) continue;
      ++goal_corridor;
      const int x = i % im.hw, y = i / im.hw;
      for (int k = 0; k < 8; ++k) {
        const int nx = x + kDx8[k], ny = y + kDy8[k];
        if (nx < 0 || ny < 0 || nx >= im.hw || ny >= im.hh) continue;
        const int j = ny * im.hw + nx;
        if (!(*passable)[j]) continue;
        const double nd = d + im.res * (k < 4 ? 1.0 : std::sqrt(2.0));
        if (nd < h2d[j]) {
          h2d[j] = nd;
          q.push({nd, j});
        }
      }
    }
  }
  int sx = 0, sy = 0;
  if (!cellOf(start.position(), &sx, &sy) || !std::isfinite(h2d[sy * im.hw + sx])) {
    r.status = PlanResult::Status::kNoPath;
    r.reason = "no corridor wide enough for the robot joins the start to the goal";
    // Whose is the smaller corridor? A goal inside something the map leaks
    // into (a check-in island seen over its sides) is the goal's fault, a
    // robot boxed in by what it has just seen is not. Counted up to the
    // goal's size.
    int64_t start_corridor = 0;
    if (cellOf(start.position(), &sx, &sy) && (*passable)[sy * im.hw + sx]) {
      std::vector<uint8_t> seen(passable->size(), 0);
      std::vector<int> stack{sy * im.hw + sx};
      seen[stack.back()] = 1;
      while (!stack.empty() && start_corridor < goal_corridor) {
        const int i = stack.back();
        stack.pop_back();
        ++start_corridor;
        const int x = i % im.hw, y = i / im.hw;
        for (int k = 0; k < 8; ++k) {
          const int nx = x + kDx8[k], ny = y + kDy8[k];
          if (nx < 0 || ny < 0 || nx >= im.hw || ny >= im.hh) continue;
          const int j = ny * im.hw + nx;
          if ((*passable)[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
      }
    }
    r.start_boxed_in = start_corridor < goal_corridor;
    return r;
  }

  ob::ScopedState<ob::SE2StateSpace> a(im.analytic_space), b(im.analytic_space);
  auto analyticLength = [&](const Pose2& from, const Pose2& to) {
    a->setXY(from.x, from.y);
    a->setYaw(from.yaw);
    b->setXY(to.x, to.y);
    b->setYaw(to.yaw);
    return im.analytic_space->distance(a.get(), b.get());
  };
  // The Reeds–Shepp length (4-5 µs a call, the search's largest cost) only
  // matters near the goal: farther, the obstacle-aware 2D distance exceeds
  // it, and both are lower bounds, so skipping it there keeps the heuristic
  // admissible.
  const double rs_radius = options_.analytic_heuristic_radius;
  auto heuristic = [&](const Pose2& p) {
    int x = 0, y = 0;
    const double d2 = cellOf(p.position(), &x, &y) ? h2d[y * im.hw + x] : inf;
    const double rs = !any_heading && d2 < rs_radius ? analyticLength(p, goal) : 0.0;
    return options_.heuristic_weight * std::max(rs, d2);
  };

  std::vector<Node> nodes;
  nodes.push_back({start, 0.0, -1, 1, 0.0});
  auto keyOf = [&](const Pose2& p) -> int64_t {
    const int64_t x = static_cast<int64_t>(std::floor((p.x - im.origin.x()) / im.res));
    const int64_t y = static_cast<int64_t>(std::floor((p.y - im.origin.y()) / im.res));
    int64_t t = static_cast<int64_t>(std::floor((wrap(p.yaw) + M_PI) / (2 * M_PI) * options_.heading_bins));
    t = std::clamp<int64_t>(t, 0, options_.heading_bins - 1);
    return (y * im.hw + x) * options_.heading_bins + t;
  };
  std::unordered_map<int64_t, int> best;  // key -> node index of the best g so far
  best[keyOf(start)] = 0;
  struct Open {
    double f;
    int64_t order;  // insertion order: deterministic ties
    int node;
    double g;
    // Equal f: the deeper node first (fewer expansions on plateaus), then
    // the earlier one (deterministic).
    bool operator>(const Open& o) const { return f != o.f ? f > o.f : g != o.g ? g < o.g : order > o.order; }
  };
  std::priority_queue<Open, std::vector<Open>, std::greater<Open>> open;
  int64_t order = 0;
  open.push({heuristic(start), order++, 0, 0.0});
  // Collision checks along motions every 0.1 m: the covering circles (0.3 m)
  // cannot pass a blocked cell between two checks, and the margin absorbs
  // what a check between them would add.
  const double sample = 0.1;
  const std::vector<int> directions = options_.allow_reverse ? std::vector<int>{1, -1} : std::vector<int>{1};
  std::vector<double> steers;
  for (int k = 0; k < options_.steer_samples; ++k)
    steers.push_back(-planning_steer_ + 2.0 * planning_steer_ * k / (options_.steer_samples - 1));

  int goal_node = -1;
  std::vector<Pose2> analytic_tail;
  std::vector<bool> analytic_reverse;
  std::vector<uint8_t> closed;
  while (!open.empty()) {
    const Open top = open.top();
    open.pop();
    if (static_cast<size_t>(top.node) >= closed.size()) closed.resize(nodes.size() + 1, 0);
    if (closed[top.node]) continue;
    closed[top.node] = 1;
    const Node cur = nodes[top.node];
    if ((r.expansions & 63) == 0 && meter) {
      metered.flush();
      if (meter->cancelled()) {
        r.status = PlanResult::Status::kBudgetExhausted;
        r.reason = "cancelled";
        return r;
      }
    }
    if (++r.expansions > options_.max_expansions) {
      r.status = PlanResult::Status::kBudgetExhausted;
      r.reason = "no path within " + std::to_string(options_.max_expansions) + " expansions";
      r.expansions = options_.max_expansions;
      return r;
    }
    // Reached (within a cell and a heading bin)?
    if ((cur.pose.position() - goal.position()).norm() < 0.5 * im.res &&
        (any_heading || std::abs(wrap(cur.pose.yaw - goal.yaw)) < M_PI / options_.heading_bins)) {
      goal_node = top.node;
      break;
    }
    // The analytic shot: sample the Reeds–Shepp (Dubins) curve to the goal.
    if (r.expansions % options_.analytic_every == 1 || options_.analytic_every == 1) {
      // A position goal is shot at along the chord from the node to it.
      Pose2 aim = goal;
      if (any_heading) {
        const Vec2 d = goal.position() - cur.pose.position();
        aim.yaw = d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : cur.pose.yaw;
      }
      const double len = analyticLength(cur.pose, aim);
      bool ok = std::isfinite(len);
      std::vector<Pose2> tail;
      std::vector<bool> rev;
      const int n = std::max(1, static_cast<int>(std::ceil(len / sample)));
      a->setXY(cur.pose.x, cur.pose.y);
      a->setYaw(cur.pose.yaw);
      b->setXY(aim.x, aim.y);
      b->setYaw(aim.yaw);
      ob::ScopedState<ob::SE2StateSpace> s(im.analytic_space);
      bool first = true;
      auto at = [&](double t) {
        im.interpolate(a.get(), b.get(), t, &first, s.get());
        return Pose2{s->getX(), s->getY(), s->getYaw()};
      };
      // Coarse first (every 5th sample), so that most failing shots fail fast.
      for (int i = 5; ok && i < n; i += 5) ok = free(at(static_cast<double>(i) / n));
      if (ok) {
        // The curve's segments (t where each ends, driven backwards?): every
        // change of direction is sampled exactly, and each sample's direction
        // is its segment's.
        std::vector<std::pair<double, bool>> segments;
        if (im.rs) {
          const ob::ReedsSheppStateSpace::ReedsSheppPath& path = im.rs_path;
          double done = 0.0;
          for (double piece : path.length_) {
            if (std::abs(piece) < 1e-12) continue;
            done += std::abs(piece);
            segments.push_back({done / path.length(), piece < 0.0});
          }
        }
        if (segments.empty()) segments.push_back({1.0, false});
        segments.back().first = 1.0;
        std::vector<double> ts;
        for (int i = 1; i <= n; ++i) ts.push_back(static_cast<double>(i) / n);
        for (const auto& seg : segments) ts.push_back(seg.first);
        std::sort(ts.begin(), ts.end());
        ts.erase(std::unique(ts.begin(), ts.end(), [](double x, double y) { return y - x < 1e-9; }), ts.end());
        size_t seg = 0;
        for (size_t i = 0; ok && i < ts.size(); ++i) {
          while (seg + 1 < segments.size() && ts[i] > segments[seg].first + 1e-9) ++seg;
          const Pose2 p = at(ts[i]);
          ok = free(p);
          rev.push_back(segments[seg].second);
          tail.push_back(p);
        }
      }
      if (ok) {
        goal_node = top.node;
        analytic_tail = std::move(tail);
        analytic_reverse = std::move(rev);
        r.analytic = true;
        break;
      }
    }
    for (int dir : directions) {
      for (double steer : steers) {
        const double kappa = std::tan(steer) / vehicle_.wheelbase;
        // Integrate the primitive in short pieces, checking each.
        Pose2 p = cur.pose;
        bool ok = true;
        const int pieces = std::max(1, static_cast<int>(std::ceil(options_.step / sample)));
        for (int i = 0; i < pieces && ok; ++i) {
          p = drive(p, kappa, dir * options_.step / pieces);
          ok = free(p);
        }
        if (!ok) continue;
        double g = cur.g + options_.step * (dir < 0 ? options_.reverse_penalty : 1.0) +
                   options_.steer_penalty * std::abs(steer) * options_.step +
                   options_.steer_change_penalty * std::abs(steer - cur.steer);
        if (cur.parent >= 0 && dir != cur.direction) g += options_.switch_penalty;
        const int64_t key = keyOf(p);
        auto it = best.find(key);
        if (it != best.end() && nodes[it->second].g <= g) continue;
        nodes.push_back({p, g, top.node, dir, steer});
        const int idx = static_cast<int>(nodes.size()) - 1;
        best[key] = idx;
        open.push({g + heuristic(p), order++, idx, g});
      }
    }
  }
  if (goal_node < 0) {
    r.status = PlanResult::Status::kNoPath;
    r.reason = "every reachable state was explored without reaching the goal (" + std::to_string(r.expansions) +
               " expansions)";
    return r;
  }
  // Back to the start, re-sampling every primitive for the output path.
  std::vector<int> chain;
  for (int i = goal_node; i >= 0; i = nodes[i].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  r.path.push_back({start, false});
  for (size_t k = 1; k < chain.size(); ++k) {
    const Node& n = nodes[chain[k]];
    const double kappa = std::tan(n.steer) / vehicle_.wheelbase;
    Pose2 p = nodes[chain[k - 1]].pose;
    const int pieces = std::max(1, static_cast<int>(std::ceil(options_.step / sample)));
    for (int i = 0; i < pieces; ++i) {
      p = drive(p, kappa, n.direction * options_.step / pieces);
      r.path.push_back({p, n.direction < 0});
    }
  }
  for (size_t i = 0; i < analytic_tail.size(); ++i) r.path.push_back({analytic_tail[i], analytic_reverse[i]});
  // Without the analytic shot the search stopped within half a cell and a
  // heading bin of the goal; the path ends there (never snapped, which would
  // be a jump the vehicle cannot drive).
  r.smoothed_segments = smoothPath(
      &r.path, [this](const Pose2& q) { return footprintClearance(q); }, margin, 1.0 / turningRadius(),
      options_.smoother);
  r.min_clearance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < r.path.size(); ++i) {
    if (i > 0) r.length += (r.path[i].pose.position() - r.path[i - 1].pose.position()).norm();
    r.min_clearance = std::min(r.min_clearance, footprintClearance(r.path[i].pose));
  }
  r.status = PlanResult::Status::kFound;
  return r;
}

}  // namespace trolleybot::skills
