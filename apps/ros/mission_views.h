#pragma once
/// What the mission publishes for RViz (config/trolleybot.rviz) and for a
/// user's own tree or state machine (docs/ros.md): the hybrid map's layers
/// as markers, the band M_o as an OccupancyGrid, the planned path, the
/// footprint, the current targets, the mission's status and its health.

#include <memory>
#include <string>

#include <ros/ros.h>

#include "nodes/mission_context.h"

namespace trolleybot::apps::ros {

/// What the node adds to the status line.
struct MissionStatus {
  std::string state;    ///< waiting | running | paused | holding | returning | ended
  std::string hold;     ///< why it holds
  std::string outcome;  ///< when ended
  long overruns = 0, periods = 0;
  double period_p99_ms = 0.0;
  long clouds = 0, scans = 0, dropped = 0, holds = 0;
  int jumps = 0;
};

class MissionViews {
 public:
  /// Advertises on the node's private namespace (`pnh`); `map_frame` is the frame of everything.
  MissionViews(::ros::NodeHandle& pnh, const std::string& map_frame);
  ~MissionViews();
  /// Publishes what is due at `now` [s]: the map layers at 1 Hz, the path,
  /// footprint, targets and status at 5 Hz, diagnostics at 1 Hz.
  void publish(const nodes::MissionContext& ctx, const MissionStatus& status, double now, bool force = false);
  /// The status alone (before the mission starts, after it ended).
  void publishStatus(const nodes::MissionContext* ctx, const MissionStatus& status);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string frame_;
  double next_map_ = -1e300, next_fast_ = -1e300;
};

}  // namespace trolleybot::apps::ros
