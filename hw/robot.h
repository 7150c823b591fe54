#pragma once
/// The robot boundary: everything the mission executive may ask of a robot.
/// Implemented by the built-in simulator (hw/sim) and by the roscpp bridge (hw/ros).

#include <optional>
#include <string>
#include <vector>

#include "common/clock.h"
#include "common/geometry.h"
#include "common/scan.h"

namespace trolleybot::hw {

/// A drive command for a car-like (bicycle) base.
struct Command {
  double v = 0.0;      ///< [m/s] desired forward speed (negative reverses)
  double steer = 0.0;  ///< [rad] desired front-wheel steering angle
};

/// A trolley seen by the front camera, in the map frame.
struct TrolleyDetection {
  Pose2 pose;            ///< trolley centre and heading (+x points away from the handle)
  double range = 0.0;    ///< [m] from the camera
  double bearing = 0.0;  ///< [rad] in the camera frame
};

/// The dock's marker (a fiducial on a mast over the dock, seen over a held
/// trolley) as the camera sees it: the dock's pose in the base frame. Not
/// in the map frame, as detections are: it is what fixes the map frame.
struct DockSighting {
  Pose2 dock_in_base;  ///< the dock's pose (the release point, its heading) relative to the base
  double range = 0.0;  ///< [m] from the camera
};

struct GraspResult {
  bool success = false;
  std::string reason;  ///< why it failed (tolerances, nothing in reach)
};

/// Where a gripper action (startGrasp / startRelease) stands.
struct GripperStatus {
  enum class State { kIdle, kRunning, kSucceeded, kFailed };
  State state = State::kIdle;
  std::string reason;  ///< why it failed
};

class Robot {
 public:
  virtual ~Robot() = default;
  virtual const Clock& clock() const = 0;
  /// Odometry pose in the map frame (FAST-LIO on the real robot).
  virtual Pose2 pose() const = 0;
  virtual double speed() const = 0;
  /// [rad] the front wheel's measured steering angle.
  virtual double steeringAngle() const = 0;
  /// The newest LiDAR scan not yet returned, if any.
  virtual std::optional<Scan> pollScan() = 0;
  /// Trolleys the camera sees now.
  virtual std::vector<TrolleyDetection> detections() = 0;
  /// The dock's marker, when the camera sees it now; a robot without one
  /// never does.
  virtual std::optional<DockSighting> dockSighting() { return std::nullopt; }
  virtual void command(const Command& cmd) = 0;
  virtual GraspResult grasp() = 0;
  /// Releases a held trolley; false when nothing is held.
  virtual bool release() = 0;
  virtual bool holdingTrolley() const = 0;
  /// The gripper as an action that takes time (a real gripper closes in
  /// seconds): start it, poll it every control period until it has
  /// succeeded or failed, cancel it when the mission's node is halted. The
  /// defaults run grasp() and release() at once (the simulator's gripper);
  /// a robot whose gripper takes time overrides all four.
  virtual void startGrasp() {
    const GraspResult r = grasp();
    gripper_ = {r.success ? GripperStatus::State::kSucceeded : GripperStatus::State::kFailed, r.reason};
  }
  virtual void startRelease() {
    gripper_ = release() ? GripperStatus{GripperStatus::State::kSucceeded, ""}
                         : GripperStatus{GripperStatus::State::kFailed, "nothing is held"};
  }
  virtual GripperStatus pollGripper() { return gripper_; }
  virtual void cancelGripper() {
    if (gripper_.state == GripperStatus::State::kRunning) gripper_ = {};
  }
  /// Advances one control period: the simulator integrates, ROS spins and sleeps.
  virtual void step() = 0;

 private:
  GripperStatus gripper_;
};

}  // namespace trolleybot::hw
