#include "hw/sim/sweep.h"

#include <cmath>
#include <limits>

#include "hw/sim/route.h"

namespace trolleybot::hw::sim {

namespace {

/// Moves the footprint centre along `path` at `speed`, heading along the path,
/// one control period per call. Returns false when the path is done or blocked.
class PathPlayer {
 public:
  PathPlayer(const std::vector<Vec2>& path, double centre_offset) : path_(path), offset_(centre_offset) {}
  bool advance(Simulator& sim, double distance) {
    while (seg_ + 1 < path_.size()) {
      const Vec2 a = path_[seg_], b = path_[seg_ + 1];
      const double len = (b - a).norm();
      if (along_ + distance <= len) {
        along_ += distance;
        const Vec2 d = (b - a) / std::max(len, 1e-9);
        const Vec2 c = a + along_ * d;
        const double yaw = std::atan2(d.y(), d.x());
        // Turn towards the path heading as far as the rectangle fits here.
        const double current = sim.pose().yaw;
        const double turn = wrapAngle(yaw - current);
        std::vector<double> headings;
        for (double f : {1.0, 0.5, 0.25, 0.0}) headings.push_back(current + f * turn);
        // Wedged (a door too tight to turn in): any heading that fits, nearest first.
        for (int k = 1; k <= 8; ++k)
          for (double sgn : {1.0, -1.0}) headings.push_back(yaw + sgn * k * M_PI / 8);
        for (double h : headings) {
          const Pose2 base{c.x() - offset_ * std::cos(h), c.y() - offset_ * std::sin(h), wrapAngle(h)};
          if (!sim.collidesAt(base)) return sim.stepTo(base);
        }
        return false;
      }
      distance -= len - along_;
      along_ = 0.0;
      ++seg_;
    }
    return false;
  }

 private:
  const std::vector<Vec2>& path_;
  double offset_;
  size_t seg_ = 0;
  double along_ = 0.0;
};

}  // namespace

SweepResult runCoverageSweep(Simulator& sim, double max_time, double target,
                             const std::function<void(const Simulator&)>& progress, double progress_period,
                             const std::function<bool(const Simulator&)>& keep_going) {
  const BaseOptions& base = sim.options().robot.base;
  const double dt = 1.0 / sim.options().control_rate;
  const double speed = base.max_speed;
  // The path is for the footprint centre, with the clearance of half the
  // footprint's width plus a margin; the heading turns only as far as it fits.
  const double centre_offset = 0.5 * (base.front_overhang - base.rear_overhang);
  const double clearance = 0.5 * base.width + 0.15;
  GroundTruthRouter router(sim.world(), clearance);
  const Vec2 centre0 = sim.pose().transform({centre_offset, 0.0});
  const std::vector<Vec2> cells = router.reachableCells(centre0);
  const FloorGrid& cov_grid = sim.coverage().grid();
  SweepResult r;
  const double t0 = sim.clock().now();
  double next_progress = t0 + progress_period;
  std::vector<uint8_t> abandoned(cov_grid.size(), 0);
  bool stopped = false;
  while (!stopped && sim.clock().now() - t0 < max_time && sim.coverage().fraction() < target) {
    // Nearest reachable cell whose floor is not yet seen (straight-line distance).
    const Vec2 p = sim.pose().transform({centre_offset, 0.0});
    double best = std::numeric_limits<double>::infinity();
    Vec2 goal = p;
    for (const Vec2& c : cells) {
      const int k = cov_grid.cellIndex(c);
      if (k < 0 || sim.coverage().seen()[k] || abandoned[k]) continue;
      const double d = (c - p).squaredNorm();
      if (d < best) {
        best = d;
        goal = c;
      }
    }
    if (!std::isfinite(best)) break;  // everything reachable is seen (or given up on)
    const int goal_cell = cov_grid.cellIndex(goal);
    // The path starts at the centre, or where the centre has left the
    // router's free space (the player ends a path within a step of its
    // end, beside an obstacle: a sweep of near coverage goes there) at the
    // nearest reachable cell; else every goal failed from there on and the
    // sweep ended with the floor left unseen.
    Vec2 start = p;
    if (!router.reachable(p)) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const Vec2& c : cells)
        if ((c - p).squaredNorm() < nearest) {
          nearest = (c - p).squaredNorm();
          start = c;
        }
    }
    const auto path = router.path(start, goal);
    if (path.empty()) {
      abandoned[goal_cell] = 1;
      continue;
    }
    ++r.goals;
    PathPlayer player(path, centre_offset);
    while (sim.clock().now() - t0 < max_time) {
      if (!player.advance(sim, speed * dt)) break;
      if (progress && sim.clock().now() >= next_progress) {
        progress(sim);
        next_progress += progress_period;
        if (keep_going && !keep_going(sim)) {
          stopped = true;
          break;
        }
      }
      if (sim.coverage().seen()[goal_cell]) break;  // seen on the way: pick the next one
    }
    if (stopped) break;
    // Wait for the next scan at the goal before judging it unseeable.
    for (int k = 0; k < 2 && !sim.coverage().seen()[goal_cell]; ++k) sim.stepTo(sim.pose());
    if (!sim.coverage().seen()[goal_cell]) abandoned[goal_cell] = 1;
  }
  r.coverage = sim.coverage().fraction();
  r.time = sim.clock().now() - t0;
  r.collisions = static_cast<int>(sim.collisions().size());
  r.reached_target = r.coverage >= target;
  return r;
}

}  // namespace trolleybot::hw::sim
