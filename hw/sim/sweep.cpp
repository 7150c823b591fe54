#include "hw/sim/sweep.h"

#include <cmath>
#include <limits>

#include "hw/sim/route.h"

namespace trolleybot::hw::sim {

SweepResult runCoverageSweep(Simulator& sim, double max_time, double target,
                             const std::function<void(const Simulator&)>& progress, double progress_period) {
  const BaseOptions& base = sim.options().base;
  const double dt = 1.0 / sim.options().control_rate;
  // Clearance for the rear axle: half the width, and room for the front to swing.
  GroundTruthRouter router(sim.world(), base.width / 2 + 0.2);
  PurePursuit follower(base, 1.0, 1.0);
  const std::vector<Vec2> cells = router.reachableCells(sim.pose().position());
  const FloorGrid& cov_grid = sim.coverage().grid();
  SweepResult r;
  const double t0 = sim.clock().now();
  double next_progress = t0 + progress_period;
  std::vector<uint8_t> abandoned(cov_grid.size(), 0);
  while (sim.clock().now() - t0 < max_time && sim.coverage().fraction() < target) {
    // Nearest reachable cell whose floor is not yet seen (straight-line distance).
    const Vec2 p = sim.pose().position();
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
    const auto path = router.path(p, goal);
    const int goal_cell = cov_grid.cellIndex(goal);
    if (path.empty()) {
      abandoned[goal_cell] = 1;
      continue;
    }
    ++r.goals;
    follower.setPath(path);
    const double goal_start = sim.clock().now();
    while (!follower.done() && sim.clock().now() - t0 < max_time) {
      sim.command(follower.update(sim.pose(), dt));
      sim.step();
      if (progress && sim.clock().now() >= next_progress) {
        progress(sim);
        next_progress += progress_period;
      }
      if (sim.coverage().seen()[goal_cell]) break;  // seen on the way: pick the next one
      if (sim.clock().now() - goal_start > 60.0) {
        abandoned[goal_cell] = 1;
        break;
      }
    }
  }
  sim.command({});
  r.coverage = sim.coverage().fraction();
  r.time = sim.clock().now() - t0;
  r.collisions = static_cast<int>(sim.collisions().size());
  r.reached_target = r.coverage >= target;
  return r;
}

}  // namespace trolleybot::hw::sim
