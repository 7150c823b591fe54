#pragma once
/// The value types the mission's skills exchange (paper Sec. IV): a target
/// for the next cycle, and the trolleys the camera has confirmed.

#include <cstdint>
#include <optional>
#include <string>

#include "common/geometry.h"

namespace trolleybot::skills {

enum class TargetKind { kNone = 0, kFrontier, kProposal, kTrolley };
const char* toString(TargetKind k);
/// "frontier" | "proposal" | "trolley" | "none"; false for anything else.
bool parseTargetKind(const std::string& s, TargetKind* out);

/// One target of target selection: where it is and where the robot goes for it.
struct Target {
  TargetKind kind = TargetKind::kNone;
  Vec2 point{0, 0};  ///< the frontier point, the proposal's centroid, the trolley's centre
  Pose2 goal;        ///< the pose to drive to: before the frontier, the viewpoint, the pre-grasp pose
  int id = -1;       ///< proposal track id or trolley id; frontier: its index in the map
  int room = 0;      ///< the map room it lies in (0: none)
  int group = 0;     ///< T1..T4 (0: chosen without the TSP — a trolley in view)
};

/// A trolley the camera confirmed, and what became of it.
struct KnownTrolley {
  /// kGone: not where it was seen (in view and not detected for
  /// manipulation.gone_after camera frames): someone moved it; if the camera
  /// finds it elsewhere, that is a new trolley.
  enum class State { kSeen, kHeld, kCollected, kFailed, kGone };
  int id = -1;
  Pose2 pose;  ///< centre and heading (handle at -x), the latest detections' mean
  /// Where it stood before the robot first put it down somewhere else (the
  /// report matches the world's trolleys by it).
  std::optional<Pose2> found_at;
  State state = State::kSeen;
  int sightings = 0;
  double first_seen = 0.0, last_seen = 0.0;  ///< [s]
  double collected_at = -1.0;                ///< [s]
  /// [s] when it was found gone (-1: it is not; records before version 8:
  /// its last sighting). Someone moved it between last_seen and then.
  double gone_at = -1.0;
  int grasp_attempts = 0;
  int slips = 0;         ///< times it slipped out of the gripper on the way to the dock
  bool slipped = false;  ///< it slipped and the tree has not asked yet (TrolleySlipped)
  int missed = 0;        ///< camera frames in a row it was in clear view and not detected
  int proposal = -1;     ///< the proposal track it confirmed (-1: seen directly)
  /// The LiDAR had returns in its footprint while the camera saw it
  /// (manipulation.gone_returns): a trolley, not a false detection.
  bool lidar_seen = false;
  /// The camera saw it within manipulation.gone_range, where the LiDAR's
  /// returns are dense enough that finding none says something. A trolley
  /// seen only from farther (then moved) was taken for a false detection.
  bool lidar_looked = false;
  /// Whether it stood where it is when the robot first saw that floor
  /// (kStood), or the map had seen the floor under it bare and someone put
  /// it there since (kPut: a trolley moved, when one is gone); kUnknown
  /// until the LiDAR has seen enough of it from near.
  enum class Arrival : uint8_t { kUnknown, kStood, kPut };
  Arrival arrival = Arrival::kUnknown;
  std::string reason;  ///< why it failed
};
const char* toString(KnownTrolley::State s);

}  // namespace trolleybot::skills
