#pragma once
/// A raster of a world's floor: which cells are free (no solid stands on
/// them), their connected components, and clearance masks for a robot. Used
/// for ground-truth coverage, reachability checks and world generation.

#include <cstdint>
#include <vector>

#include "common/occupancy_grid.h"
#include "hw/sim/sim_options.h"
#include "hw/sim/world.h"

namespace trolleybot::hw::sim {

class FloorGrid {
 public:
  /// Rasterizes at `resolution` [m]; trolleys count as occupied when `with_trolleys`.
  FloorGrid(const World& world, double resolution, bool with_trolleys);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double resolution() const { return res_; }
  const Vec2& origin() const { return origin_; }
  size_t size() const { return free_.size(); }
  /// -1 when outside the grid.
  int cellIndex(const Vec2& p) const;
  Vec2 cellCenter(int index) const;
  bool isFree(int index) const { return index >= 0 && free_[index] != 0; }
  const std::vector<uint8_t>& freeMask() const { return free_; }
  double freeArea() const;

  /// 4-connected components of free cells; labels (-1 for occupied) and sizes.
  std::vector<int> components(std::vector<int>* sizes) const;
  /// Free cells 4-connected to the cell containing p (empty mask if p is not free).
  std::vector<uint8_t> componentOf(const Vec2& p) const;
  /// Cells whose centre is at least `clearance` [m] from every occupied cell.
  std::vector<uint8_t> clearanceMask(double clearance) const;
  /// Cells of `mask` connected (8- or 4-neighbour) to the cell containing p.
  std::vector<uint8_t> floodFill(const std::vector<uint8_t>& mask, const Vec2& p, bool eight_connected = true) const;
  /// The largest 8-connected component of `mask` (all zeros when the mask is empty).
  std::vector<uint8_t> largestComponent(const std::vector<uint8_t>& mask) const;
  /// Marks solids in the raster as occupied (used to add trolleys or furniture).
  void occupy(const Polygon2& convex_footprint);

 private:
  double res_;
  Vec2 origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<uint8_t> free_;
};

/// The world's ground truth as a planner's grid at `resolution`: occupied
/// where a solid the robot's body would hit stands (walls, furniture,
/// trolleys when `with_trolleys`; a table top above the body is free), free
/// elsewhere. For planning on ground truth in tests, benches and `plan`.
OccupancyGrid2D blockingGrid(const World& world, const BaseOptions& base, double resolution, bool with_trolleys = true);

/// The floor footprints of the solids that block the base (those below its
/// body height), as polygons; trolleys' parts only with `with_trolleys`.
std::vector<Polygon2> blockingPolygons(const World& world, const BaseOptions& base, bool with_trolleys = true);

}  // namespace trolleybot::hw::sim
