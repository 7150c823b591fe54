#pragma once
/// The mission executive (DESIGN.md "The mission loop"): one deterministic
/// loop on the robot's clock, in four stages every control period —
///  - sense: the clock, odometry, the scans (each taken in for mapping and
///    for the safety guard; mapped latency_periods later), the camera's
///    detections matched to the confirmed trolleys;
///  - decide: the tree, ticked at its own rate;
///  - act: the navigator's step (the NMPC's command) through the SafetyGuard
///    to the robot;
///  - report: traces, progress lines, the caller's bookkeeping.
/// What takes long — planning, target selection, a scan's preparation —
/// runs on the workers (common/workers.h) and the stages never wait for it:
/// a result is used in the period it is due (simulated timing: the loop
/// waits there for a worker that is late, counted as wait_ms; wall-clock
/// timing: whenever it arrives). Nothing it decides with reads a wall
/// clock; the wall-clock times it records are statistics.

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bt/factory.h"
#include "common/option_table.h"
#include "common/workers.h"
#include "nodes/mission_context.h"
#include "nodes/safety_guard.h"

namespace trolleybot::nodes {

/// How often leaves (actions, conditions) of one type ran and how they ended (from the tree's
/// transitions): retries, waits, back-ups and failures, for the summary.
struct NodeCounts {
  int started = 0, succeeded = 0, failed = 0, halted = 0;
};

/// The mission's running counts (the journal carries them across a restart).
struct MissionTally {
  double distance = 0.0;
  int scans = 0, ticks = 0;
  int safety_stops = 0, safety_stop_episodes = 0, blind_stops = 0, frames_repeated = 0;
  int holds = 0;
  double held_s = 0.0;
  std::map<std::string, NodeCounts> node_counts;
};

struct ExecutiveOptions {
  double tick_rate = 10.0;        ///< [Hz] BT ticks (on the robot's clock)
  double max_sim_time = 1800.0;   ///< [s] the mission ends (timeout) here
  double progress_period = 10.0;  ///< [s] of simulated time between progress lines (0: none)
  /// Asked every control period: true ends the mission as `aborted` (SIGINT,
  /// SIGTERM, an operator's abort). Optional.
  std::function<bool()> stop_requested;
  /// Events, progress lines and traces as they happen (not owned; null: none).
  EventSink* sink = nullptr;
  /// Simulated (the clock waits for late workers: reproducible) or wall clock (a robot).
  WorkTiming timing = WorkTiming::kSimulated;
  /// Asked every control period: non-empty, the mission holds for that
  /// reason (paused by the operator, an e-stop, a silent sensor): the tree
  /// is halted at once (its nodes cancel their navigation and gripper
  /// actions), the robot is commanded to stop, nothing ticks; sensing and
  /// mapping go on. When it is empty again the tree starts over from its
  /// root (the mission's trees re-select their target every cycle). Optional.
  std::function<std::string()> hold;
  /// Asked every control period: true, the running tree is halted and
  /// `home_tree` ticked instead from then on (the operator's "return home";
  /// it ends the mission as `returned_home` when it succeeds). Optional.
  std::function<bool()> return_home;
  bt::Tree* home_tree = nullptr;
  /// Called at the end of every control period with what gives the counts
  /// so far (the mission journal decides there whether a snapshot is due,
  /// and asks for the counts only then). Optional.
  std::function<void(const std::function<MissionTally()>&)> checkpoint;
  /// A resumed mission: when it started (ctx.start_time, the time limit and
  /// the progress lines count from it; NaN: now) and the counts of the run
  /// before, added to this run's.
  double mission_start = std::numeric_limits<double>::quiet_NaN();
  MissionTally carried;
};
/// The numbers' table (the one range check; `trolleybot run`'s --tick-rate,
/// --max-sim-time and --progress are these keys).
const OptionTable<ExecutiveOptions>& executiveOptionTable();

/// Wall-clock milliseconds per stage, one entry per event.
struct MissionTimes {
  std::vector<double> mapping, tick, control, robot_step;
  /// A period's own work on the loop's thread: sense (with mapping's share
  /// there), decide and act — not the robot's step, not waits for workers.
  std::vector<double> period;
  double wait_ms = 0.0;  ///< waiting for late workers in all (simulated timing)
};

struct MissionResult {
  /// complete (the tree succeeded and exploration is finished: no open
  /// frontier left), incomplete (the tree succeeded before that), gave_up (the tree failed), timeout
  /// (max_sim_time), error (a node threw: `reason`), aborted (stop_requested),
  /// returned_home (the home tree succeeded after return_home).
  std::string outcome;
  std::string reason;  ///< what ended it, in words
  double sim_time = 0.0, wall_time = 0.0, distance = 0.0;
  int scans = 0, ticks = 0;
  int safety_stops = 0;          ///< control periods whose command the safety check replaced by a stop
  int blind_stops = 0;           ///< control periods stopped for want of a LiDAR frame (safety.scan_timeout)
  int frames_repeated = 0;       ///< LiDAR frames not used: they repeated the one before (a frozen driver)
  int safety_stop_episodes = 0;  ///< runs of such periods without a break
  MissionTimes times;
  std::map<std::string, NodeCounts> node_counts;  ///< by node type (registration ID)
  int64_t jobs = 0;                               ///< handed to the workers
  int stale_results = 0;  ///< plans computed on an older map, blocked on the newer one, planned again
  int holds = 0;          ///< episodes in which the mission held (ExecutiveOptions::hold)
  double held_s = 0.0;    ///< [s] of the robot's clock spent holding
};

class Executive {
 public:
  Executive(MissionContext& context, bt::Tree& tree, const ExecutiveOptions& options);
  ~Executive();
  /// Runs the mission to its end. `after_period` is called after every
  /// control period (the caller's ground-truth bookkeeping); `progress`
  /// returns extra text for the progress lines (e.g. the coverage).
  MissionResult run(const std::function<void(const MissionContext&)>& after_period = {},
                    const std::function<std::string()>& progress = {});

 private:
  /// Sense: false when the mission ends here (time limit, stop request).
  bool sense(MissionResult* res);
  /// Decide: false when the tree ended the mission.
  bool decide(MissionResult* res);
  /// Act: the command sent.
  skills::ControlCommand act();
  void report(const skills::ControlCommand& cmd, const std::function<void(const MissionContext&)>& after_period,
              const std::function<std::string()>& progress);
  /// Maps the scans due this period and takes in the new ones; the scans mapped.
  int mapScans(MissionTimes* times);
  void observeTrolleys();
  /// A held trolley the gripper no longer holds: slipped out (logged, a seen trolley again).
  void noticeSlip();
  /// The counts so far, the carried ones included.
  MissionTally tally(const MissionResult& res) const;
  /// Seen trolleys in clear view that the camera has not detected for
  /// manipulation.gone_after frames: gone (logged; someone moved them).
  void noticeGone(const std::vector<int>& detected);
  /// The newest scan's band-height returns about a seen trolley: inside its
  /// footprint (grown by manipulation.gone_margin, off the map's walls),
  /// and near the camera's line to its near side.
  struct LidarView {
    int inside = 0;
    int in_front = 0;
  };
  LidarView lidarAt(const Pose2& trolley, const Vec2& eye, const Vec2& near_side) const;
  /// Judges, once the map holds enough of its footprint, whether seen
  /// trolley `id` stood where it is when the robot first saw that floor, or
  /// was put there since (KnownTrolley::arrival, logged).
  void judgeArrival(int id);
  /// Whether `scan` repeats the frame before it point for point (a frozen driver): then it is not used.
  bool repeatedFrame(const Scan& scan);
  /// The odometry moved more in one period than the base can drive
  /// (localization.realign_jump): a relocalisation. The localizer re-aligns
  /// around the mission's pose of the period before, as after a restart,
  /// and keeps that pose if no scan fixes it (it is good to a period's
  /// driving). Logs how the re-alignment ended.
  void noticeOdometryJump(const Pose2& odom);

  MissionContext& ctx_;
  /// Starts holding (halts the tree) or stops; false while the mission holds.
  bool holdIfAsked(MissionResult* res);
  void subscribe(bt::Tree& tree);

  bt::Tree* tree_;  ///< the tree ticked: the mission's, or the home tree after return_home
  bool going_home_ = false;
  std::string hold_;  ///< why the mission holds now ("": it does not)
  double hold_since_ = 0.0;
  ExecutiveOptions options_;
  Workers workers_;
  SafetyGuard guard_;
  struct PendingScan;
  std::vector<std::unique_ptr<PendingScan>> pending_scans_;  ///< oldest first
  double period_ = 0.05;                                     ///< [s] the control period, from the simulated clock
  long period_index_ = 0;                                    ///< control periods so far
  double t0_ = 0.0, last_now_ = 0.0, next_tick_ = 0.0, next_progress_ = 0.0;
  Vec2 last_position_{0.0, 0.0};
  /// The odometry's pose of the period before (a jump beyond the base's
  /// reach is re-aligned: noticeOdometryJump).
  std::optional<Pose2> last_odom_;
  bool jump_realigning_ = false;      ///< the localizer re-aligns after a jump (its end is logged)
  double last_dock_sighting_ = -1e9;  ///< [s] the dock's marker last seen (the log's)
  bt::NodeStatus status_ = bt::NodeStatus::IDLE;
  long trace_count_ = 0;
  std::map<std::string, NodeCounts> node_counts_;
  uint64_t last_frame_hash_ = 0;
  size_t last_frame_size_ = 0;
  bool repeating_ = false;
  int frames_repeated_ = 0;
  Pose2 last_frame_pose_;
  int empty_periods_ = 0;  ///< control periods the gripper has been empty while a trolley is held
  static constexpr int kSlipPeriods = 3;
};

}  // namespace trolleybot::nodes
