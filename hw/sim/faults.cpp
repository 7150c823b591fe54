#include "hw/sim/faults.h"

#include <cmath>

namespace trolleybot::hw::sim {

const OptionTable<FaultOptions>& faultOptionTable() {
  using O = FaultOptions;
  static const auto t =
      OptionTable<O>()
          .number("odometry_drift", &O::odometry_drift, 0.0, 0.5, "",
                  "the odometry's translation is off by this fraction of the distance driven")
          .number("yaw_drift", &O::yaw_drift, -360.0, 360.0, "deg/min",
                  "the odometry's heading turns away from the truth this fast while the base moves")
          .number("jump_time", &O::jump_time, -1.0, 1e7, "s",
                  "the odometry jumps once at this simulated time (a relocalisation); negative = never")
          .number("jump_distance", &O::jump_distance, 0.0, 100.0, "m", "the jump's length, in a random direction")
          .number("jump_yaw", &O::jump_yaw, 0.0, 180.0, "deg", "and its turn, of a random sign")
          .number("lidar_burst_interval", &O::lidar_burst_interval, 0.0, 1e7, "s",
                  "LiDAR frames are lost in bursts starting on average this often (0 = never, else at least 1 s)")
          .number("lidar_burst_min", &O::lidar_burst_min, 0.05, 600.0, "s", "a burst lasts at least this")
          .number("lidar_burst_max", &O::lidar_burst_max, 0.0, 600.0, "s", "and at most this")
          .number("lidar_frozen_rate", &O::lidar_frozen_rate, 0.0, 1.0, "",
                  "probability that a frame repeats the previous one (a frozen driver)")
          .number("camera_false_positive", &O::camera_false_positive, 0.0, 1.0, "",
                  "probability per camera frame of a trolley reported where there is none")
          .number("grasp_failure", &O::grasp_failure, 0.0, 1.0, "",
                  "probability that a grasp that would have held fails")
          .number("slip_interval", &O::slip_interval, 0.0, 1e7, "s",
                  "a held trolley slips out after this long on average; 0 = never")
          .integer("people", &O::people, 0, 100, "people walking through the building (they wait for the robot)")
          .number("people_speed_min", &O::people_speed_min, 0.1, 3.0, "m/s", "each walks at a speed between this")
          .number("people_speed_max", &O::people_speed_max, 0.1, 3.0, "m/s", "and this")
          .number("door_close_time", &O::door_close_time, -1.0, 1e7, "s",
                  "one of the world's doors closes at this simulated time; negative = never")
          .integer("trolleys_moved", &O::trolleys_moved, 0, 1000,
                   "trolleys moved by someone after the camera first saw them")
          .number("move_delay", &O::move_delay, 0.0, 1e7, "s", "each moves this long after it was first seen")
          .require([](const O& o) { return o.people_speed_min <= o.people_speed_max; },
                   "people_speed_min must not exceed people_speed_max")
          .require([](const O& o) { return o.lidar_burst_min <= o.lidar_burst_max; },
                   "lidar_burst_min must not exceed lidar_burst_max")
          .require([](const O& o) { return o.lidar_burst_interval == 0.0 || o.lidar_burst_interval >= 1.0; },
                   "lidar_burst_interval must be 0 (never) or at least 1 s");
  return t;
}

bool FaultOptions::isValid(std::string* why) const { return faultOptionTable().check(*this, why); }

bool FaultOptions::any() const {
  return odometry_drift > 0.0 || yaw_drift != 0.0 || jump_time >= 0.0 || lidar_burst_interval > 0.0 ||
         lidar_frozen_rate > 0.0 || camera_false_positive > 0.0 || grasp_failure > 0.0 || slip_interval > 0.0 ||
         people > 0 || door_close_time >= 0.0 || trolleys_moved > 0;
}

void OdometryDrift::advance(const FaultOptions& o, const Pose2& before, const Pose2& after, double dt) {
  if (!started_) {
    odom_ = before;
    started_ = true;
  }
  // The step in the base's frame before it, as the odometry measures it.
  const Vec2 d = before.inverseTransform(after.position());
  const double turn = wrapAngle(after.yaw - before.yaw);
  const bool moved = d.norm() > 1e-9 || std::abs(turn) > 1e-9;
  const double scale = 1.0 + o.odometry_drift;
  const double yaw_error = moved ? o.yaw_drift * M_PI / 180.0 / 60.0 * dt : 0.0;
  odom_ = odom_.compose({scale * d.x(), scale * d.y(), turn + yaw_error});
  error_ = odom_.compose(after.inverse());
}

void OdometryDrift::jump(const Pose2& truth, double distance, double angle, double yaw) {
  if (!started_) {
    odom_ = error_.compose(truth);
    started_ = true;
  }
  odom_ = {odom_.x + distance * std::cos(angle), odom_.y + distance * std::sin(angle), wrapAngle(odom_.yaw + yaw)};
  error_ = odom_.compose(truth.inverse());
}

void OdometryDrift::restart(const Pose2& truth) {
  odom_ = {0.0, 0.0, 0.0};
  started_ = true;
  error_ = odom_.compose(truth.inverse());
}

void OdometryDrift::save(ArchiveWriter& w) const {
  w.section("odometry drift");
  w.pose(odom_);
  w.boolean(started_);
  w.pose(error_);
}

void OdometryDrift::load(ArchiveReader& r) {
  r.section("odometry drift");
  odom_ = r.pose("odometry pose");
  started_ = r.boolean("odometry started");
  error_ = r.pose("odometry error");
}

}  // namespace trolleybot::hw::sim
