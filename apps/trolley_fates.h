#pragma once
/// What became of every trolley of a simulated world, told from the
/// mission's own trolleys (the report's "trolleys" and the map's notes).

#include <string>
#include <vector>

#include "common/geometry.h"
#include "skills/mission_types.h"

namespace trolleybot::apps {

/// One trolley of the world, as the simulator has it at the end.
struct WorldTrolley {
  Pose2 start;             ///< where it stood when the mission began
  Pose2 now;               ///< where it is at the end
  bool collected = false;  ///< released within the dock's radius
  bool fetchable = true;   ///< the base could fetch it from its start (ground truth, at load)
  /// Moved by someone: the base could fetch it where it was left (the same
  /// ground-truth test at `now`); a trolley moved out of reach does not
  /// count as reachable.
  bool fetchable_where_left = true;
  bool cut_off = false;  ///< behind the door that closed
  struct Move {
    double t = 0.0;
    Pose2 to;
  };
  std::vector<Move> moves;  ///< moved by someone after it was seen, in order
};

struct FateInputs {
  std::vector<WorldTrolley> world;
  std::vector<skills::KnownTrolley> mission;  ///< the mission's trolleys (TrolleyRegistry)
  Pose2 dock;
  double dock_radius = 0.0;
  bool dock_reachable = true;
  double door_closed_at = -1.0;  ///< [s]
  std::string outcome;           ///< the mission's
};

struct TrolleyFate {
  int world_index = -1;
  Pose2 pose;
  int mission_id = -1;  ///< the mission's trolley matched to it (the one delivered, if one was)
  std::string fate;     ///< collected | failed | seen | gone | held | missed_dock | never_seen
  bool fetchable = true;
  std::string reason;
  double first_seen = -1.0, collected_at = -1.0;
};

/// Matches the world's trolleys to the mission's: the mission's trolley
/// first seen within 1.5 m of where one stood, then one seen within 1.5 m of
/// each place someone moved it to. A trolley the simulator has at the dock
/// that no delivered trolley of the mission matched was delivered under
/// another id (found again after it was moved, or after the robot put it
/// down): the unmatched delivered trolley first seen nearest to where it
/// was last known is that one, and the fate names both.
std::vector<TrolleyFate> trolleyFates(const FateInputs& in);

}  // namespace trolleybot::apps
