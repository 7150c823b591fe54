#pragma once
/// Exact ray casting against a World of vertical prisms, a flat floor at z = 0
/// and a piecewise-constant ceiling. A 3D ray at elevation φ is the horizontal
/// ray of its azimuth with z(d) = z0 + tan(φ)·d, so the horizontal intervals
/// are computed once per LiDAR column and reused by every row.

#include <Eigen/Core>
#include <vector>

#include "hw/sim/world.h"

namespace trolleybot::hw::sim {

/// Where a horizontal ray is inside one prism's footprint.
struct RayInterval {
  double t_in = 0.0;   ///< [m] horizontal distance of entry (0 if the ray starts inside)
  double t_out = 0.0;  ///< [m] horizontal distance of exit
  double z_min = 0.0;
  double z_max = 0.0;
  PointClass label = PointClass::kNone;
  int trolley = -1;
};

/// A stretch of the horizontal ray under one ceiling height.
struct CeilingSpan {
  double t0 = 0.0;
  double t1 = 0.0;
  double height = 0.0;
};

struct RayHit {
  bool hit = false;
  double distance = 0.0;  ///< [m] horizontal distance to the hit
  double z = 0.0;         ///< [m] height of the hit point
  PointClass label = PointClass::kNone;
  int trolley = -1;
};

class RayCaster {
 public:
  /// Indexes the world's static solids on a uniform grid of `cell_size` metres.
  explicit RayCaster(const World& world, double cell_size = 1.0);

  /// Replaces the movable solids (trolley parts); they are tested without the grid.
  void setMovable(std::vector<Prism> parts);
  const std::vector<Prism>& movable() const { return movable_; }
  const World& world() const { return world_; }

  /// Prism intervals along the horizontal ray with t_in < max_d and t_out > 0,
  /// sorted by t_in. `dir` must be a unit vector.
  void intervals(const Vec2& origin, const Vec2& dir, double max_d, std::vector<RayInterval>* out) const;
  /// Ceiling heights along the horizontal ray over [0, max_d], in order.
  void ceilingSpans(const Vec2& origin, const Vec2& dir, double max_d, std::vector<CeilingSpan>* out) const;

  /// First surface hit along z(d) = z0 + slope·d for d in [0, max_d]: a prism,
  /// the floor (z = 0) or the ceiling (including the vertical face of a step
  /// in the ceiling). Parts of trolley `ignore_trolley` are passed through.
  static RayHit firstHit(const std::vector<RayInterval>& intervals, const std::vector<CeilingSpan>& ceiling, double z0,
                         double slope, double max_d, int ignore_trolley = -1);

  /// One 3D ray from `origin` at the given azimuth and elevation [rad], up to
  /// `max_range` (3D distance).
  RayHit cast(const Eigen::Vector3d& origin, double azimuth, double elevation, double max_range) const;

  /// Static and movable solids whose footprint's bounding box overlaps [lo, hi].
  void query(const Vec2& lo, const Vec2& hi, std::vector<const Prism*>* out) const;

 private:
  struct Solid {
    const Prism* prism;
    double c, s;  // cos / sin of the box yaw
  };
  bool intersect(const Solid& solid, const Vec2& o, const Vec2& d, double* t_in, double* t_out) const;
  void collect(const Solid& solid, const Vec2& o, const Vec2& d, double max_d, std::vector<RayInterval>* out) const;

  const World& world_;
  std::vector<Solid> solids_;
  std::vector<Prism> movable_;
  std::vector<Solid> movable_solids_;
  double cell_ = 1.0;
  Vec2 origin_{0.0, 0.0};
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;
  mutable std::vector<unsigned> stamp_;
  mutable unsigned stamp_counter_ = 0;
};

}  // namespace trolleybot::hw::sim
