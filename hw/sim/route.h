#pragma once
/// Routes on ground truth, for demos, evaluation routes and tests (never for
/// the mission, which must plan on its own map): shortest paths on the
/// simulator's configuration-space grid.

#include <vector>

#include "hw/sim/floor_grid.h"
#include "hw/sim/sim_options.h"

namespace trolleybot::hw::sim {

class GroundTruthRouter {
 public:
  /// Plans for the base's centre with `clearance` [m] from every floor solid.
  GroundTruthRouter(const World& world, double clearance, double resolution = 0.1);
  bool reachable(const Vec2& p) const;
  /// 8-connected A* from `from` to `to`, preferring cells at least 1.2 m from
  /// obstacles, shortcut by line of sight; empty when unreachable.
  std::vector<Vec2> path(const Vec2& from, const Vec2& to) const;
  /// Reachable cell centres, for choosing goals.
  std::vector<Vec2> reachableCells(const Vec2& from) const;

 private:
  bool lineFree(const Vec2& a, const Vec2& b) const;
  FloorGrid grid_;
  std::vector<uint8_t> cspace_;
  std::vector<float> clearance_;  // [m] to the nearest occupied cell
};

}  // namespace trolleybot::hw::sim
