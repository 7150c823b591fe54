#pragma once
/// The executive's safety check (issue #11), outside the tree: every control
/// period the command is checked against the returns of the newest raw scan
/// (band height, the robot's body and load masked) before it reaches the
/// base. A command is replaced by a stop when the footprint, where it would
/// be after this period and a full stop from the commanded speed along the
/// commanded arc, comes within `margin` of a return — unless the robot
/// already stands that near and the command takes it no nearer: a robot
/// that passed a door jamb at 2.5 cm (a plan at a fifth of the planner's
/// margin, the follower a few millimetres off it) may drive on along it or
/// away from it, never towards it. Below half the margin only a command that
/// increases the distance passes.

#include <deque>
#include <utility>
#include <vector>

#include "common/geometry.h"
#include "common/robot_model.h"
#include "skills/control/nmpc.h"

namespace trolleybot::nodes {

struct SafetyCheckInput {
  Pose2 pose;                                     ///< the robot now
  double period = 0.05;                           ///< [s] the control period
  double margin = 0.03;                           ///< [m]
  const std::vector<Vec2>* points = nullptr;      ///< returns, map frame
  const std::vector<Polygon2>* ignore = nullptr;  ///< returns inside these never stop the robot
};

/// The smallest signed distance [m] from the footprint at `pose` to the
/// points (negative: inside), looking only at points within `reach` of the
/// footprint's boundary (+inf when none is); `nearest`, when given, gets
/// that point (left as it is when none is).
double footprintDistance(const Polygon2& footprint, const std::vector<Vec2>& points,
                         const std::vector<Polygon2>* ignore, double reach, Vec2* nearest = nullptr);

/// The smallest footprintDistance over the parts of a body (each a polygon
/// placed at `pose`, given in the base frame).
double bodyDistance(const std::vector<Polygon2>& parts, const Pose2& pose, const std::vector<Vec2>& points,
                    const std::vector<Polygon2>* ignore, double reach, Vec2* nearest = nullptr);

/// Whether `cmd` must be replaced by a stop (the rule above). `parts` is
/// the body in the base frame: the base's footprint and, when one is held,
/// the load's outline where the grasp put it. The footprint is checked at
/// every 5 cm along the arc to the stop, not only at its end: while
/// turning, a corner of a long load swings out and back.
bool commandUnsafe(const RobotBase& base, const std::vector<Polygon2>& parts, const SafetyCheckInput& in,
                   const skills::ControlCommand& cmd);
/// The same for a body that is one rectangle (`geometry`'s footprint).
bool commandUnsafe(const RobotBase& base, const skills::VehicleGeometry& geometry, const SafetyCheckInput& in,
                   const skills::ControlCommand& cmd);

/// Counts the safety check's stops and says when waiting longer helps
/// nothing: stopped for `patience` [s] within twice that span (a robot
/// creeping along a return alternates a stopped period and one that passes,
/// so "without a break" would never come). An episode is a stretch of stops
/// less than half a second apart.
class SafetyStopPatience {
 public:
  explicit SafetyStopPatience(double patience) : patience_(patience) {}
  /// A stop at `now` [s], after a control period of `period` [s]; true when
  /// the patience is used up (the window then starts afresh).
  bool stop(double now, double period);
  /// Whether the last stop() began an episode.
  bool newEpisode() const { return new_episode_; }
  int episodes() const { return episodes_; }
  /// [s] stopped within the window after the last stop().
  double stoppedInWindow() const { return stopped_; }

 private:
  double patience_;
  double last_ = -1e9;
  double stopped_ = 0.0;
  bool new_episode_ = false;
  int episodes_ = 0;
  std::deque<std::pair<double, double>> recent_;  ///< (time, period) of the stops in the window
};

}  // namespace trolleybot::nodes
