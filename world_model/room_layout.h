#pragma once
/// The geometric room layout of paper Sec. III-B: room polygons
/// (M_layout^room) traced from the room labels, and wall line segments
/// (M_layout^wall) fitted to the walls-only occupancy layer and kept from
/// update to update.
///
/// Walls: the outlines of the occupied cells (both faces of a wall) are
/// simplified into polylines (Douglas–Peucker at `simplify_tolerance`);
/// every edge at least `min_length` long is a candidate. A candidate joins a
/// kept segment when it runs along it — within `association_distance` of
/// its line at both ends, at most `association_angle` off its direction,
/// and overlapping it or within `association_gap` of its end along it —
/// and then stretches that segment over both (the direction of the longer
/// one kept); otherwise it is a new segment with a new id (the paper: "new
/// walls are added as separate segments"). Segments are never removed: the
/// walls layer only loses a wall when later scans see through it, which the
/// layout treats as noise. Deterministic: candidates in the order the
/// outlines are traced.

#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/occupancy_grid.h"

namespace trolleybot::world_model {

struct WallLayoutOptions {
  double min_length = 0.5;            ///< [m] shorter outline edges are no wall segment
  double simplify_tolerance = 0.15;   ///< [m] Douglas–Peucker tolerance of the outlines
  double association_distance = 0.2;  ///< [m] a candidate this near a kept segment's line runs along it
  double association_angle = 0.2;     ///< [rad] ... and at most this far off its direction
  double association_gap = 0.3;       ///< [m] ... and overlapping it or at most this beyond its end
  bool isValid(std::string* why) const;
};

struct WallSegment {
  int id = 0;
  Vec2 a{0, 0}, b{0, 0};
  double length() const { return (b - a).norm(); }
};

class WallLayout {
 public:
  explicit WallLayout(const WallLayoutOptions& options = {});
  /// Fits the walls layer's occupied cells and merges the result into the
  /// kept segments; returns how many new segments it added.
  int update(const OccupancyGrid2D& walls);
  const std::vector<WallSegment>& segments() const { return segments_; }
  /// For a loaded map: the segments as they were saved.
  void restore(std::vector<WallSegment> segments);

 private:
  WallLayoutOptions options_;
  std::vector<WallSegment> segments_;
  int next_id_ = 1;
};

/// The outline of each room of a label grid (labels per cell of `grid`,
/// row-major; 0 = none): the outer boundary of the room's largest
/// 8-connected piece through the centres of its border cells, simplified at
/// `tolerance` [m], counter-clockwise. polygons[k] is room id `ids[k]`'s;
/// a room whose piece is a single cell or a line gets an empty polygon.
std::vector<Polygon2> roomPolygons(const OccupancyGrid2D& grid, const std::vector<int32_t>& labels,
                                   const std::vector<int>& ids, double tolerance = 0.1);

}  // namespace trolleybot::world_model
