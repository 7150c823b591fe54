#pragma once
/// The act stage's last word (nodes/safety_check.h's rule, with its state):
/// every command the follower gives passes through a SafetyGuard before it
/// reaches the base. It keeps the band-height returns of the newest raw scan
/// (the body and load masked, re-masked when a grasp or a release changes the
/// load; the load where the grasp put it, MissionContext::held_load), replaces a command that would bring the footprint
/// within `safety_margin` of one by a stop, counts the stops and their episodes, and fails the navigation when stopped
/// for `safety_stop_patience` — the tree then backs up or re-plans from where the robot stands.

#include <optional>
#include <vector>

#include "common/scan.h"
#include "nodes/mission_context.h"
#include "nodes/safety_check.h"

namespace trolleybot::nodes {

class SafetyGuard {
 public:
  explicit SafetyGuard(MissionContext& context);

  /// A new raw scan: its returns are what the next commands are checked against.
  void takeScan(const Scan& raw);
  /// The command to send for `cmd` this period (`period` [s] long): `cmd`
  /// itself, or a stop when it is unsafe.
  skills::ControlCommand filter(const skills::ControlCommand& cmd, double period);

  int stops() const { return stops_; }
  /// Periods stopped because no LiDAR frame had come for safety.scan_timeout.
  int blindStops() const { return blind_stops_; }
  int episodes() const { return patience_.episodes(); }
  /// The returns checked against (map frame).
  const std::vector<Vec2>& points() const { return points_; }

 private:
  void prepare(const Scan& raw);

  MissionContext& ctx_;
  std::vector<Vec2> points_;  ///< band-height returns of the newest scan, map frame
  /// The body checked, base frame: the base's footprint and the held load's
  /// outline grown by safety.load_allowance.
  std::vector<Polygon2> parts_;
  /// The scan they came from and whether the load was masked out of it: a
  /// grasp or a release between scans changes the mask (right after a grasp
  /// the trolley's own returns lay inside the footprint with the load and
  /// stopped the robot; right after a release they were missing).
  std::optional<Scan> scan_;
  bool holding_ = false;
  SafetyStopPatience patience_;
  int stops_ = 0;
  bool blind_ = false;  ///< stopped for want of a frame now
  int blind_stops_ = 0;
  double last_log_ = -1e9;  ///< [s] when a stop was last logged
};

}  // namespace trolleybot::nodes
