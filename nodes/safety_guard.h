#pragma once
/// The act stage's last word (nodes/safety_check.h's rule, with its state):
/// every command the follower gives passes through a SafetyGuard before it
/// reaches the base. It keeps the band-height returns of the newest raw scan
/// (the body and load masked, re-masked when a grasp or a release changes the
/// load; the load where the grasp put it, MissionContext::held_load), replaces a command that would bring the footprint
/// within `safety_margin` of one by a stop, counts the stops and their episodes, and fails the navigation when stopped
/// for `safety_stop_patience` — the tree then backs up or re-plans from where the robot stands.

#include <cmath>
#include <optional>
#include <vector>

#include "common/scan.h"
#include "nodes/mission_context.h"
#include "nodes/safety_check.h"

namespace trolleybot::nodes {

/// Where a held load sits on the robot (base frame), from its own returns:
/// the outline `footprint(pose, margin)` holding the most of `returns`
/// (band-height returns, base frame) within `max_shift` [m] and
/// `max_turn` [rad] of `estimate`; of equals, the nearest. The estimate
/// (the camera's mean pose of the trolley, taken where the grasp was) can
/// be a few centimetres off under a drifting odometry, and the load's own
/// returns outside its outline then stop the robot "a return within 3 cm
/// ahead". Returns `estimate` when it holds as many, or fewer than
/// `min_returns` lie near it.
template <typename Footprint>
Pose2 fitHeldLoad(const std::vector<Vec2>& returns, const Pose2& estimate, double max_shift, double max_turn,
                  int min_returns, Footprint&& footprint);

/// The returns of `now` with a return of `before` within `radius` [m]
/// (both in the base frame): what stayed where it was on the robot. Taken
/// across a turn of the base, that is the held load's own returns, not a
/// wall's (a wall moves in the base frame as the base turns; a straight
/// wall crosses where it was at one point at most). Across a straight
/// drive it is not: a wall along the way stays on its line.
std::vector<Vec2> persistentReturns(const std::vector<Vec2>& before, const std::vector<Vec2>& now, double radius);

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
  /// Whether the held load has been fitted to its returns since the grasp.
  bool loadFitted() const { return load_fitted_; }
  /// The returns checked against (map frame): those within 3 m.
  const std::vector<Vec2>& points() const { return points_; }
  /// The same returns out to the camera's range from its place, and a
  /// metre (map frame): what the LiDAR says where the camera sees, or no
  /// longer sees, a trolley.
  const std::vector<Vec2>& viewPoints() const { return view_points_; }

 private:
  void prepare(const Scan& raw);

  MissionContext& ctx_;
  std::vector<Vec2> points_;       ///< band-height returns of the newest scan within 3 m, map frame
  std::vector<Vec2> view_points_;  ///< and out to the camera's view (viewPoints)
  std::vector<Vec2> low_points_;   ///< points_ below manipulation.approach_contact_below (a trolley's frame)
  /// The body checked, base frame: the base's footprint and the held load's
  /// outline grown by safety.load_allowance.
  std::vector<Polygon2> parts_;
  /// The scan they came from and whether the load was masked out of it: a
  /// grasp or a release between scans changes the mask (right after a grasp
  /// the trolley's own returns lay inside the footprint with the load and
  /// stopped the robot; right after a release they were missing).
  std::optional<Scan> scan_;
  bool holding_ = false;
  bool load_fitted_ = false;  ///< the held load's pose fitted to its own returns (fitHeldLoad) since the grasp
  /// The first scan's returns about the held load since the grasp (base
  /// frame) and the base's heading then: the fit waits for a turn
  /// (kFitTurn) and takes only the returns that stayed put across it.
  std::optional<std::vector<Vec2>> load_first_;
  double load_first_yaw_ = 0.0;
  SafetyStopPatience patience_;
  int stops_ = 0;
  bool blind_ = false;  ///< stopped for want of a frame now
  int blind_stops_ = 0;
  double last_log_ = -1e9;  ///< [s] when a stop was last logged
};

template <typename Footprint>
Pose2 fitHeldLoad(const std::vector<Vec2>& returns, const Pose2& estimate, double max_shift, double max_turn,
                  int min_returns, Footprint&& footprint) {
  if (static_cast<int>(returns.size()) < min_returns) return estimate;
  auto count = [&](const Pose2& at) {
    const Polygon2 outline = footprint(at);
    int n = 0;
    for (const Vec2& q : returns) n += pointInPolygon(outline, q);
    return n;
  };
  const int at_estimate = count(estimate);
  Pose2 best = estimate;
  int best_n = at_estimate;
  double best_shift = 0.0;
  // Coarse, then fine about the coarse best (the outline's counts change
  // by the cell, not smoothly).
  auto search = [&](const Pose2& centre, double reach, double step, double turn_reach, double turn_step) {
    const int nx = static_cast<int>(std::round(reach / step)), ny = nx;
    const int nt = turn_step > 0.0 ? static_cast<int>(std::round(turn_reach / turn_step)) : 0;
    const Pose2 c = centre;
    for (int it = -nt; it <= nt; ++it)
      for (int iy = -ny; iy <= ny; ++iy)
        for (int ix = -nx; ix <= nx; ++ix) {
          const Pose2 p{c.x + ix * step, c.y + iy * step, wrapAngle(c.yaw + it * turn_step)};
          const double dx = p.x - estimate.x, dy = p.y - estimate.y, dt = wrapAngle(p.yaw - estimate.yaw);
          if (std::hypot(dx, dy) > max_shift + 1e-9 || std::abs(dt) > max_turn + 1e-9) continue;
          const double shift = dx * dx + dy * dy + 0.25 * dt * dt;  // a radian weighs as half a metre
          const int n = count(p);
          if (n > best_n || (n == best_n && shift < best_shift)) {
            best = p;
            best_n = n;
            best_shift = shift;
          }
        }
  };
  search(estimate, max_shift, 0.04, max_turn, 4.0 * M_PI / 180.0);
  search(best, 0.04, 0.01, 4.0 * M_PI / 180.0, 1.0 * M_PI / 180.0);
  return best_n > at_estimate ? best : estimate;
}

}  // namespace trolleybot::nodes
