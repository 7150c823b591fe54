#pragma once
/// The mission executive (DESIGN.md "The mission loop"): one deterministic
/// loop on the robot's clock. Every control period it maps each new scan
/// (HybridMapper, the robot's body and load masked), matches the camera's
/// detections to the confirmed trolleys (a detection on a proposal confirms
/// it), ticks the tree at its own rate, steps the navigator (the NMPC) and
/// sends its command through a safety check — a command that would bring
/// the footprint within `safety_margin` of a return in the newest raw scan
/// (nearer than it already is: nodes/safety_check.h) is replaced by a stop
/// and counted — then steps the robot. Nothing it
/// decides with reads a wall clock; the wall-clock times it records are
/// statistics.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bt/factory.h"
#include "nodes/mission_context.h"
#include "nodes/safety_check.h"

namespace trolleybot::nodes {

struct ExecutiveOptions {
  double tick_rate = 10.0;        ///< [Hz] BT ticks (on the robot's clock)
  double max_sim_time = 1800.0;   ///< [s] the mission ends (timeout) here
  double progress_period = 10.0;  ///< [s] of simulated time between progress lines (0: none)
  /// Asked every control period: true ends the mission as `aborted` (SIGINT,
  /// SIGTERM, an operator's abort). Optional.
  std::function<bool()> stop_requested;
  /// Events, progress lines and traces as they happen (not owned; null: none).
  EventSink* sink = nullptr;
};

/// Wall-clock milliseconds per stage, one entry per event.
struct MissionTimes {
  std::vector<double> mapping, tick, control, robot_step;
};

/// How often leaves (actions, conditions) of one type ran and how they ended (from the tree's
/// transitions): retries, waits, back-ups and failures, for the summary.
struct NodeCounts {
  int started = 0, succeeded = 0, failed = 0, halted = 0;
};

struct MissionResult {
  /// complete (the tree succeeded and exploration is finished: no open
  /// frontier left), incomplete (the tree succeeded before that), gave_up (the tree failed), timeout
  /// (max_sim_time), error (a node threw: `reason`), aborted (stop_requested).
  std::string outcome;
  std::string reason;  ///< what ended it, in words
  double sim_time = 0.0, wall_time = 0.0, distance = 0.0;
  int scans = 0, ticks = 0;
  int safety_stops = 0;          ///< control periods whose command the safety check replaced by a stop
  int safety_stop_episodes = 0;  ///< runs of such periods without a break
  MissionTimes times;
  std::map<std::string, NodeCounts> node_counts;  ///< by node type (registration ID)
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
  struct Pipeline;
  /// Maps the scans due this period (world_model.mapper.latency_periods
  /// after they arrived) and takes in the new ones; returns the scans mapped.
  int mapScans(hw::Robot& robot, MissionTimes* times);
  bool unsafe(const skills::ControlCommand& cmd) const;
  void prepareSafetyPoints(const Scan& scan);

  MissionContext& ctx_;
  bt::Tree& tree_;
  ExecutiveOptions options_;
  std::vector<Vec2> safety_points_;  ///< band-height returns of the newest scan, map frame
  /// The scan they came from and whether the load was masked out of it: a
  /// grasp or a release between scans changes the mask (right after a grasp
  /// the trolley's own returns lay inside the footprint with the load and
  /// stopped the robot; right after a release they were missing).
  std::optional<Scan> safety_scan_;
  bool safety_holding_ = false;
  double period_ = 0.05;  ///< [s] the control period, from the simulated clock
  std::unique_ptr<Pipeline> pipeline_;
  long period_index_ = 0;  ///< control periods so far (the mapping latency counts them)
  long trace_count_ = 0;
  double last_stop_log_ = -1e9;  ///< [s] when a safety stop was last logged
  SafetyStopPatience stops_;     ///< episodes and patience (skills.mission.safety_stop_patience)
  std::map<std::string, NodeCounts> node_counts_;
};

}  // namespace trolleybot::nodes
