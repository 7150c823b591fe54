#pragma once
/// The global polygonal obstacle layer of the hybrid map (paper Sec. III-C,
/// M_obstacle; DESIGN.md stage 4): the P_non_arch footprints that are not
/// trolley proposals, fused over time into one set of simple polygons, and
/// pruned where later scans see free space (a trolley pushed away, a person
/// who walked on).
///
/// Fusion: a scan's footprint that lies within `merge_tolerance` of an
/// obstacle already held adds nothing (re-observations do not let noise grow
/// the layer); one that overlaps obstacles is joined with them (CGAL's
/// regularised polygon union, exact constructions) into one obstacle that
/// keeps the smallest id; one that touches none is a new obstacle. A union
/// is kept by its outer boundary, simplified (Douglas–Peucker with
/// `simplify_tolerance`) and rounded to doubles, so that coordinates do not
/// grow in bit length from union to union.
///
/// Pruning: the scan's free space, seen from the sensor, is a star-shaped
/// polygon — per azimuth bin the distance to the nearest return in the
/// robot's height band (capped at `prune_range`), eroded by one bin to each
/// side and shortened by `prune_margin` — without the disc of
/// `prune_min_range` round the sensor (there a low thing can lie under every
/// beam: with the simulated OS1's ±45° at 1 m, the lowest beam is 0.2 m
/// above the floor at 0.8 m). Obstacles it reaches are replaced by their
/// difference with it (CGAL); pieces under `min_area` vanish. The exact
/// operation only runs on obstacles whose nearest point is nearer than the
/// largest free range across their angular span.
///
/// Deterministic: a function of the calls in order. CGAL stays inside
/// obstacle_layer.cpp.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "world_model/options.h"

namespace trolleybot::world_model {

struct MapObstacle {
  int id = 0;
  Polygon2 polygon;  ///< simple, counter-clockwise, map frame
  int sightings = 0;
  double first_seen = 0.0, last_seen = 0.0;  ///< [s]
  Vec2 lo{0, 0}, hi{0, 0};                   ///< bounding box
  bool changed = true;                       ///< since the last fillPockets
  double area() const;
};

/// What one call changed.
struct ObstacleLayerStats {
  int added = 0, merged = 0, unchanged = 0, rejected = 0;  ///< footprints by outcome
  int pruned = 0;                                          ///< obstacles cut by free space
  int removed = 0;                                         ///< obstacles that vanished
};

/// The free space of one scan as the pruning sees it: the sensor's position
/// and, per azimuth bin (bin k covers [-pi + k*2pi/n, -pi + (k+1)*2pi/n)),
/// the range up to which the scan saw no return in the height band (0: the
/// bin saw nothing, so nothing is known free there).
struct ScanFreeSpace {
  Vec2 sensor{0, 0};
  std::vector<double> free_range;
};

class ObstacleLayer {
 public:
  /// Throws InputError for invalid options.
  explicit ObstacleLayer(const ObstacleLayerOptions& options);
  ~ObstacleLayer();
  ObstacleLayer(ObstacleLayer&&) noexcept;
  ObstacleLayer& operator=(ObstacleLayer&&) noexcept;
  ObstacleLayer(const ObstacleLayer&);
  ObstacleLayer& operator=(const ObstacleLayer&);

  /// Fuses one scan's obstacle footprints (map frame). Degenerate polygons
  /// (fewer than 3 distinct vertices, zero area, not finite, self-crossing
  /// after repair) are counted as rejected, never thrown.
  ObstacleLayerStats insert(const std::vector<Polygon2>& footprints, double stamp);
  /// Cuts the scan's free space out of the obstacles.
  ObstacleLayerStats prune(const ScanFreeSpace& free);
  /// Closes each obstacle changed since the last call over the pockets the
  /// sensor never saw into: every piece of its convex hull outside it of
  /// which less than `max_free_share` is known free (`free_share` gives
  /// that share for a polygon, from the occupancy layer) joins it. Views
  /// of a long counter from around it leave a C-shaped ring of strips; its
  /// inside was never seen free, so it is filled. The free bay of an
  /// L-shaped desk stays free.
  ObstacleLayerStats fillPockets(const std::function<double(const Polygon2&)>& free_share, double max_free_share = 0.2);
  /// Removes `area` from every obstacle (where a grasped trolley stood).
  ObstacleLayerStats subtract(const Polygon2& area);
  /// Removes the obstacles last seen before `seen_before` that `gone`
  /// accepts (the occupancy layer holds their place free again: what was
  /// there moved away where no scan could prune it); counted as removed.
  ObstacleLayerStats forget(double seen_before, const std::function<bool(const MapObstacle&)>& gone);

  const std::vector<MapObstacle>& obstacles() const { return obstacles_; }
  /// Distance from p to the nearest obstacle (0 inside one), or `max_range`
  /// when none is nearer.
  double clearance(const Vec2& p, double max_range = 1e9) const;
  /// Whether p lies inside an obstacle.
  bool occupied(const Vec2& p) const { return clearance(p, 1e-9) <= 0.0; }
  double totalArea() const;

  /// Saved state: the obstacles and the next id (restore checks each polygon).
  bool restore(std::vector<MapObstacle> obstacles, int next_id);
  int nextId() const { return next_id_; }
  const ObstacleLayerOptions& options() const { return options_; }

 private:
  ObstacleLayerOptions options_;
  std::vector<MapObstacle> obstacles_;  ///< by ascending id
  int next_id_ = 1;
};

/// Distance from p to the nearest of `obstacles` (0 inside one), or
/// `max_range` when none is nearer (ObstacleLayer::clearance, and the
/// hybrid map's copy of the layer).
double clearanceTo(const std::vector<MapObstacle>& obstacles, const Vec2& p, double max_range = 1e9);

/// The free space of `points` (map frame; `z` their heights above the floor)
/// seen from `sensor`: per bin the distance to the nearest return whose
/// height lies in [band_low, band_high], capped at `max_range`; a bin with
/// no such return is `max_range` when it has a return below or above the
/// band (the floor, the ceiling: the band's beams went beyond the LiDAR's
/// range, down a long hall) and 0 (nothing known free there) when it has
/// none at all. Beams that pass over a
/// low obstacle to a wall behind it count as free up to the wall, as in the
/// band layer's ray casting; ObstacleLayer::prune therefore leaves
/// obstacles nearer than `prune_min_range`, where low things can lie under
/// every beam, alone.
ScanFreeSpace scanFreeSpace(const Vec2& sensor, const std::vector<Vec2>& points, const std::vector<double>& z,
                            double band_low, double band_high, double max_range, int bins);

/// Repairs a polygon for the boolean operations: drops non-finite input,
/// repeated and collinear vertices, orients it counter-clockwise; returns an
/// empty polygon when fewer than 3 vertices or no area remain or when it
/// crosses itself.
Polygon2 repairPolygon(const Polygon2& poly);

}  // namespace trolleybot::world_model
