#pragma once
/// The mission's pose against the odometry's drift (issue #34): a
/// correction from the odometry's frame to the map's, kept by matching
/// scans against the mission's own walls layer (world_model::ScanMatcher),
/// as slam_toolbox's or AMCL's map→odom transform. The executive reads
/// every pose through it — the robot's, each scan's sensor, each camera
/// detection — so that the map, the dock and the trolleys stay in one frame
/// while the odometry drifts. Starts at identity (the odometry's start is
/// the map's), and moves by LocalizationOptions::gain of each accepted
/// match's offset, and between the matches every scan is refined
/// (tracking) and part of its small offset applied. Deterministic: a
/// function of the scans and the map.

#include <optional>
#include <string>
#include <vector>

#include "common/archive.h"
#include "common/geometry.h"
#include "common/scan.h"
#include "world_model/hybrid_mapper.h"
#include "world_model/ndt_map.h"
#include "world_model/scan_matcher.h"

namespace trolleybot::nodes {

class Localizer {
 public:
  explicit Localizer(const world_model::LocalizationOptions& options);
  /// The odometry's pose `odom` in the map frame.
  Pose2 correct(const Pose2& odom) const { return correction_.compose(odom); }
  const Pose2& correction() const { return correction_; }
  const world_model::LocalizationOptions& options() const { return options_; }
  /// A new scan, its sensor pose the odometry's: matched against `map` when
  /// one is due, and its pose put into the map frame. False while the
  /// scan's pose is not known (re-aligning): it must not be mapped.
  bool observe(Scan* scan, const world_model::HybridMap& map);

  /// The dock's marker seen (hw::DockSighting): the dock `dock_in_base`
  /// from the base, whose odometry pose is `odom`; the dock at `dock` in the
  /// map. While enabled with LocalizationOptions::dock_marker: moves the
  /// correction by dock_gain of the way to the pose the sighting gives, and
  /// the pose counts as fixed; a sighting more than dock_max_offset from the
  /// mission's pose is refused, unless it is the dock_jump_after-th in a row
  /// whose dock, in the odometry's frame, agrees with their mean: then the
  /// pose jumps to the one their mean gives. Ignored while re-aligning. True
  /// when applied.
  bool sightDock(const Pose2& dock_in_base, const Pose2& dock, const Pose2& odom);
  /// Whether sightDock would use a sighting (the caller need not look).
  bool usesDockMarker() const { return options_.enabled && options_.dock_marker && realign_left_ == 0; }

  /// The odometry restarted (a robot's FAST-LIO after the process was
  /// killed): `prior` is where the mission last had the robot, in the map
  /// frame (the journal's), and `odom` the new odometry's pose now. The
  /// next scans are matched against the map around the prior
  /// (LocalizationOptions::realign_xy, realign_yaw_deg), whether matching
  /// is enabled or not, until one fixes the pose in both directions; the
  /// correction is then that match's. After realign_scans scans without
  /// such a match it has failed, and says why — unless `keep_prior` (the
  /// prior is good to a control period's driving: an odometry that jumped):
  /// then the prior's correction stays, and stats().realign says "kept".
  void beginRealignment(const Pose2& prior, const Pose2& odom, bool keep_prior = false);
  bool realigning() const { return realign_left_ > 0; }
  /// Why the re-alignment failed; empty while it has not.
  const std::string& realignFailure() const { return realign_failure_; }
  /// The re-alignment under way keeps its prior when no scan fixes the pose
  /// (one after an odometry jump, not after a restart).
  bool realignKeepsPrior() const { return realign_keeps_prior_; }

  struct Stats {
    int matches = 0;                   ///< tried
    int accepted = 0;                  ///< good enough to use
    int applied = 0;                   ///< that moved the correction (an offset above min_offset)
    double largest_offset = 0.0;       ///< [m] the largest accepted offset
    int tracked = 0;                   ///< scans refined between the matches (LocalizationOptions::track)
    int track_applied = 0;             ///< of those, applied
    int track_lost = 0;                ///< times the tracking lost the walls (the correlative search took over)
    int jumps = 0;                     ///< jumps the tracking took whole (two agreeing fits beyond a scan's drift)
    int new_ground = 0;                ///< losses ended on new ground (LocalizationOptions::track_new_ground)
    int over_budget = 0;               ///< corrections refused as beyond what the odometry can have drifted
    int dock_sightings = 0;            ///< of the dock's marker, applied (sightDock; the jumps among them)
    int dock_refused = 0;              ///< of the dock's marker, refused as too far from the mission's pose
    int dock_jumps = 0;                ///< runs of refused sightings that agreed, and made the pose jump
    double dock_largest_offset = 0.0;  ///< [m] the largest offset an applied sighting showed (a jump's too)
    std::string last_rejection;        ///< why the newest rejected match was
    std::vector<double> match_ms;      ///< wall clock per match, the field's rebuild included (statistics only)
    std::vector<double> track_ms;      ///< wall clock per refined scan, the field's rebuild included
    /// The re-alignment after an odometry restart or jump: "" (none), "done",
    /// "failed", "kept" (a jump's: no fix, the pose before it kept).
    std::string realign;
    int realign_scans = 0;        ///< scans it took
    double realign_offset = 0.0;  ///< [m] how far from the prior it put the robot
    double realign_offset_deg = 0.0;
    bool realign_global = false;            ///< found by the search of the whole map
    double realign_global_score = 0.0;      ///< that search's best score (its last)
    double realign_global_runner_up = 0.0;  ///< and the best far from it
  };
  const Stats& stats() const { return stats_; }

  void save(ArchiveWriter& w) const;
  /// Reads what save wrote; a mission record before version 4 holds no
  /// drift budget (the first correction after the resume is unbounded) and
  /// no dock sightings.
  void load(ArchiveReader& r);

 private:
  /// The re-alignment found the sensor at `pose` for the odometry's `odom`:
  /// the correction set, the re-alignment ended, `scan` put there.
  void realigned(const Pose2& pose, const Pose2& odom, Scan* scan, bool global);
  /// The re-alignment is over, the pose known (found or kept) at the
  /// odometry's `odom` of the scan at `stamp`: tracking and drift budget go
  /// on from there.
  void endRealignment(const Pose2& odom, double stamp);
  /// The re-alignment's search of the whole map: the pose, refined, when
  /// one place alone fits; else nullopt and why.
  std::optional<Pose2> realignGlobally(const Scan& scan, const world_model::HybridMap& map, std::string* why);
  world_model::LocalizationOptions options_;
  world_model::ScanMatcher matcher_;
  world_model::ScanMatcher wide_;   ///< the re-alignment's, realign_xy and realign_yaw_deg wide
  world_model::ScanMatcher whole_;  ///< the re-alignment's search of the whole map (realign_global)
  int whole_scans_ = -1;            ///< the map's scan count its field was built from
  world_model::NdtMap ndt_;         ///< the tracking's map of the walls (its returns' distributions)
  /// Scans in a row whose tracking fit was refused. It starts lost: the
  /// tracking begins (and its map is filled) once a correlative match has
  /// confirmed the pose.
  int lost_ = 0;
  int realign_left_ = 0;              ///< scans the re-alignment may still take
  bool realign_keeps_prior_ = false;  ///< it ends keeping the prior rather than failing
  std::string realign_failure_;
  Pose2 correction_{0.0, 0.0, 0.0};
  std::optional<Pose2> pending_;       ///< the last match's correction, waiting for one that agrees
  std::optional<Pose2> pending_jump_;  ///< the tracking's, likewise
  /// Far sightings of the dock's marker in a row (dock_jump_after): how
  /// many, and the sums of the dock's pose in the odometry's frame they gave
  /// (x, y, cos and sin of the heading), whose mean the next must agree with.
  int dock_far_run_ = 0;
  double dock_far_sum_[4] = {0.0, 0.0, 0.0, 0.0};
  /// What the odometry can have drifted since the pose was last fixed
  /// (LocalizationOptions::max_drift): [m], [rad]; from the odometry's steps.
  double drift_budget_ = 0.0, yaw_budget_ = 0.0;
  std::optional<Pose2> last_odom_;
  double last_stamp_ = 0.0;
  /// Spends the budget (a fix), or says why a correction to `target` exceeds it.
  bool withinBudget(const Pose2& target, std::string* why) const;
  void fixed() {
    drift_budget_ = yaw_budget_ = 0.0;
    has_fix_ = true;
  }
  bool has_fix_ = false;  ///< a fix since the start (or the resume): the budget bounds corrections
  long scans_ = 0;
  void matchScan(const Scan& scan, const Pose2& odom, const world_model::HybridMap& map);
  void trackScan(const Scan& scan, const Pose2& odom, const world_model::HybridMap& map);
  /// The matcher's field is rebuilt when the map has new scans or the
  /// robot is 1 m from the window's middle.
  void ensureField(const world_model::HybridMap& map, const Vec2& at);
  int field_scans_ = -1;  ///< the map's scan count the matcher's field was built at
  Vec2 field_centre_{0.0, 0.0};
  Stats stats_;
};

}  // namespace trolleybot::nodes
