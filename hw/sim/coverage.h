#pragma once
/// Ground-truth exploration coverage: the fraction of the world's reachable
/// free floor that has been within LiDAR range and line of sight so far,
/// computed on the simulator's own grid, independent of any mapping.

#include <cstdint>
#include <utility>
#include <vector>

#include "common/archive.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/ray_caster.h"

namespace trolleybot::hw::sim {

class CoverageTracker {
 public:
  /// Reachable floor: free cells 4-connected to world.start (trolleys do not
  /// block floor, they move).
  CoverageTracker(const World& world, double resolution);

  /// Marks reachable cells seen from a sensor at (xy, z): along `rays`
  /// horizontal rays up to `range`, stopped by the first solid spanning the
  /// sensor height (low furniture does not block the view over it).
  void observe(const RayCaster& caster, const Vec2& sensor_xy, double sensor_z, double range, int rays, double stamp);
  /// The same from rays already cast: ray k leaves at `sensor_yaw` +
  /// 2πk/reach.size() and reaches reach[k] [m] (SimScan::horizontal_reach).
  void observeReaches(const Vec2& sensor_xy, double sensor_yaw, const std::vector<float>& reach, double stamp);

  double fraction() const { return reachable_cells_ ? static_cast<double>(seen_cells_) / reachable_cells_ : 0.0; }
  /// The seen fraction of the reachable cells set in `mask` (on grid()), e.g. drivableFloor().
  double fractionOf(const std::vector<uint8_t>& mask) const;
  double reachableArea() const { return reachable_cells_ * grid_.resolution() * grid_.resolution(); }
  double seenArea() const { return seen_cells_ * grid_.resolution() * grid_.resolution(); }
  /// (stamp, fraction) after each observe().
  const std::vector<std::pair<double, double>>& series() const { return series_; }
  const FloorGrid& grid() const { return grid_; }
  const std::vector<uint8_t>& reachable() const { return reachable_; }
  const std::vector<uint8_t>& seen() const { return seen_; }
  /// What was seen and when (the journal); load() expects the same world and resolution.
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  FloorGrid grid_;
  std::vector<uint8_t> reachable_;
  std::vector<uint8_t> seen_;
  size_t reachable_cells_ = 0;
  size_t seen_cells_ = 0;
  std::vector<std::pair<double, double>> series_;
  std::vector<RayInterval> scratch_;
  /// Marks the reachable cells along a ray from o in direction d up to `reach`.
  void markRay(const Vec2& o, const Vec2& d, double reach);
};

}  // namespace trolleybot::hw::sim
