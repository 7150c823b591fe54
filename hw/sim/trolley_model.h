#pragma once
/// The airport trolley as a composite of vertical prisms: a deck, four corner
/// posts, a slatted basket (LiDAR beams pass between the slats, as they pass
/// through a real wire basket) and a handle bar at the rear. Dimensions and the
/// check against the paper's proposal thresholds are in docs/worlds.md.

#include <vector>

#include "hw/sim/world.h"

namespace trolleybot::hw::sim {

struct TrolleyModel {
  static constexpr double kLength = 0.70;        ///< [m] along +x (handle at -x)
  static constexpr double kWidth = 0.60;         ///< [m]
  static constexpr double kHeight = 0.95;        ///< [m] top of the handle bar
  static constexpr double kHandleBehind = 0.05;  ///< [m] handle bar behind the frame's rear edge

  /// Parts in the world frame for a trolley at `pose`, each tagged with `index`.
  static std::vector<Prism> parts(const Pose2& pose, int index);
  /// Solid footprint rectangle of the frame (collision, coverage, reachability);
  /// the handle bar, above the base's bumper, is not part of it.
  static Polygon2 footprint(const Pose2& pose);
  /// Where the gripper takes the trolley: the middle of the handle bar, heading
  /// along the trolley's +x (the robot pushes it from behind).
  static Pose2 handlePose(const Pose2& pose);
};

}  // namespace trolleybot::hw::sim
