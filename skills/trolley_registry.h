#pragma once
/// The trolleys the camera has confirmed (paper Sec. IV-A: a trolley the
/// camera identifies becomes the goal at once). Each detection (map frame)
/// is matched to the nearest known trolley within `trolley_match_distance`
/// — held ones excepted — or starts a new one; a new trolley near a pending
/// proposal confirms that proposal. Its estimate is the mean of its
/// sightings, exponential past `sighting_memory` of them (it follows the
/// map frame when the localisation corrects the pose). A detection of a collected or failed
/// trolley is recognised as such and changes nothing. A detection of nothing
/// known is tentative until seen `min_sightings` times (each within
/// `confirm_window` of the one before): a detector's false positive is one
/// frame somewhere, a trolley in view is seen frame after frame. A trolley
/// gone (kGone: not where it was seen) matches no detection.

#include <vector>

#include "common/archive.h"

#include "skills/mission_types.h"
#include "skills/target_options.h"
#include "world_model/object_proposals.h"

namespace trolleybot::skills {

class TrolleyRegistry {
 public:
  explicit TrolleyRegistry(const ManipulationOptions& options = {});

  struct Observation {
    std::vector<int> in_view;                    ///< trolleys (state kSeen) seen by this call
    std::vector<std::pair<int, int>> confirmed;  ///< (trolley, proposal) pairs newly confirmed
    std::vector<int> created;                    ///< trolleys newly known
  };
  /// Camera detections (trolley centre poses, map frame) at time `t`.
  Observation observe(const std::vector<Pose2>& detections, double t,
                      const std::vector<world_model::TrackedProposal>& proposals);

  KnownTrolley* find(int id);
  const KnownTrolley* find(int id) const;
  const std::vector<KnownTrolley>& trolleys() const { return trolleys_; }
  /// Whether `k` is more than the camera's word: the LiDAR had returns in
  /// its footprint while the camera saw it (KnownTrolley::lidar_seen), the
  /// camera never saw it near enough for the LiDAR's silence to count
  /// (KnownTrolley::lidar_looked), or the gone rule does not ask the LiDAR
  /// (manipulation.gone_returns 0). A gone trolley that is not may have
  /// been a false detection.
  bool corroborated(const KnownTrolley& k) const {
    return k.lidar_seen || !k.lidar_looked || options_.gone_returns <= 0;
  }
  /// Marks a trolley; false for an unknown id.
  bool setState(int id, KnownTrolley::State state, double t = -1.0, const std::string& reason = "");
  void restore(std::vector<KnownTrolley> trolleys);
  /// Everything, tentative sightings and the next id included (the journal).
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  ManipulationOptions options_;
  std::vector<KnownTrolley> trolleys_;
  /// Detections of nothing known, not yet seen min_sightings times.
  struct Tentative {
    Pose2 pose;  ///< the first sighting
    std::vector<Pose2> sightings;
    double first_seen = 0.0, last_seen = 0.0;
  };
  std::vector<Tentative> tentative_;
  int next_id_ = 0;
};

}  // namespace trolleybot::skills
