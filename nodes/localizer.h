#pragma once
/// The mission's pose against the odometry's drift (issue #34): a
/// correction from the odometry's frame to the map's, kept by matching
/// scans against the mission's own walls layer (world_model::ScanMatcher),
/// as slam_toolbox's or AMCL's map→odom transform. The executive reads
/// every pose through it — the robot's, each scan's sensor, each camera
/// detection — so that the map, the dock and the trolleys stay in one frame
/// while the odometry drifts. Starts at identity (the odometry's start is
/// the map's), and moves by LocalizationOptions::gain of each accepted
/// match's offset. Deterministic: a function of the scans and the map.

#include <optional>
#include <string>
#include <vector>

#include "common/archive.h"
#include "common/geometry.h"
#include "common/scan.h"
#include "world_model/hybrid_mapper.h"
#include "world_model/scan_matcher.h"

namespace trolleybot::nodes {

class Localizer {
 public:
  explicit Localizer(const world_model::LocalizationOptions& options);
  /// The odometry's pose `odom` in the map frame.
  Pose2 correct(const Pose2& odom) const { return correction_.compose(odom); }
  const Pose2& correction() const { return correction_; }
  /// A new scan, its sensor pose the odometry's: matched against `map` when
  /// one is due, and its pose put into the map frame.
  void observe(Scan* scan, const world_model::HybridMap& map);

  struct Stats {
    int matches = 0;               ///< tried
    int accepted = 0;              ///< good enough to use
    int applied = 0;               ///< that moved the correction (an offset above min_offset)
    double largest_offset = 0.0;   ///< [m] the largest accepted offset
    std::string last_rejection;    ///< why the newest rejected match was
    std::vector<double> match_ms;  ///< wall clock per match, the field's rebuild included (statistics only)
  };
  const Stats& stats() const { return stats_; }

  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  world_model::LocalizationOptions options_;
  world_model::ScanMatcher matcher_;
  Pose2 correction_{0.0, 0.0, 0.0};
  std::optional<Pose2> pending_;  ///< the last match's correction, waiting for one that agrees
  long scans_ = 0;
  int field_scans_ = -1;  ///< the map's scan count the matcher's field was built at
  Stats stats_;
};

}  // namespace trolleybot::nodes
