#pragma once
/// Ground truth of a simulated building: walls, obstacles, pillars, ceiling
/// heights, trolleys and the dock. Everything solid is a vertical prism (a box
/// or a cylinder between two heights) so that ray casting splits into a 2D
/// cast per LiDAR column and a cheap 1D test per row.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "common/geometry.h"

namespace trolleybot::hw::sim {

/// Ground-truth class of a LiDAR return (kept aside for evaluation only).
enum class PointClass : uint8_t {
  kNone = 0,
  kFloor = 1,
  kCeiling = 2,
  kWall = 3,
  kObstacle = 4,
  kPillar = 5,
  kTrolley = 6,
  kPerson = 7  ///< someone walking through (sim.faults.people); never a solid of a world file
};
const char* toString(PointClass c);
/// Parses "wall", "obstacle", "pillar" (the classes a world file may give a solid).
bool parseSolidClass(const std::string& s, PointClass* out);

/// Top of a solid that reaches whatever ceiling is above it.
constexpr double kToCeiling = std::numeric_limits<double>::infinity();

/// A vertical prism: an oriented box or a cylinder, from z_min to z_max.
struct Prism {
  enum class Shape : uint8_t { kBox, kCylinder };
  Shape shape = Shape::kBox;
  Vec2 center{0.0, 0.0};
  Vec2 half_extent{0.0, 0.0};  ///< box half sizes along its own x, y [m]
  double yaw = 0.0;            ///< box orientation [rad]
  double radius = 0.0;         ///< cylinder radius [m]
  double z_min = 0.0;
  double z_max = kToCeiling;
  PointClass label = PointClass::kObstacle;
  int trolley = -1;  ///< index of the trolley this part belongs to, -1 for static solids

  static Prism box(const Vec2& center, const Vec2& size, double yaw, double z_min, double z_max, PointClass label);
  static Prism cylinder(const Vec2& center, double radius, double z_min, double z_max, PointClass label);
  /// A wall from a to b of the given thickness, floor to ceiling.
  static Prism wall(const Vec2& a, const Vec2& b, double thickness);

  /// Floor footprint as a convex polygon (cylinders as a 16-gon, circumscribed).
  Polygon2 footprint() const;
  /// Radius of the bounding circle around center.
  double boundingRadius() const;
  bool contains(const Vec2& p) const;
  /// Whether this solid stands on the floor and blocks the floor under it.
  bool touchesFloor() const { return z_min < 0.05; }
};

/// A floor region whose ceiling has its own height (later regions override earlier).
struct CeilingRegion {
  Polygon2 polygon;
  double height = 3.0;  ///< [m]
};

/// A trolley on the floor. Its parts come from trolley_model.h.
struct Trolley {
  Pose2 pose;  ///< centre of the footprint; +x points from the handle to the nose
};

struct Dock {
  Pose2 pose;           ///< where a trolley is to be released
  double radius = 1.0;  ///< [m] a trolley whose centre ends within it counts as collected
};

/// A room of the ground truth (generators and imports that know them):
/// for scoring the room layout, never visible to the mapper.
struct GroundTruthRoom {
  enum class Kind : uint8_t { kRoom, kCorridor };
  Polygon2 polygon;
  Kind kind = Kind::kRoom;
};

/// A doorway: the gap in a wall between `a` and `b` that a door would
/// close (floor to `height`, `thickness` thick). Generated worlds record
/// theirs; a world file may list them (`doors:`). The simulator closes one
/// for sim.faults.door_close_time.
struct Doorway {
  Vec2 a{0.0, 0.0}, b{0.0, 0.0};
  double thickness = 0.15;  ///< [m]
  double height = 2.1;      ///< [m] the door's top
  /// The closed door as a solid (a wall prism across the gap).
  Prism closed() const;
  double width() const { return (b - a).norm(); }
};

struct World {
  std::string name;
  std::string source;  ///< file or generator spec it came from
  std::vector<Prism> solids;
  double default_ceiling = 3.0;  ///< [m]
  std::vector<CeilingRegion> ceiling_regions;
  std::vector<Trolley> trolleys;
  Dock dock;
  Pose2 start;
  Vec2 bounds_min{0.0, 0.0};
  Vec2 bounds_max{0.0, 0.0};
  std::vector<GroundTruthRoom> rooms;  ///< empty when the source gives none
  std::vector<Doorway> doors;          ///< empty when the source gives none

  double ceilingAt(const Vec2& p) const;
  double maxCeiling() const;
  /// Grows bounds_min/max to enclose every solid, trolley, the dock and the start.
  void fitBounds(double margin = 0.5);
};

}  // namespace trolleybot::hw::sim
