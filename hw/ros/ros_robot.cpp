#include "hw/ros/ros_robot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Int8.h>
#include <std_msgs/String.h>
#include <std_msgs/UInt64MultiArray.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "common/errors.h"

namespace trolleybot::hw::ros {

namespace {

Eigen::Isometry3d toIsometry(const geometry_msgs::Transform& t) {
  geometry_msgs::Pose p;
  p.position.x = t.translation.x;
  p.position.y = t.translation.y;
  p.position.z = t.translation.z;
  p.orientation = t.rotation;
  return isometryOf(p);
}

double wallNow() { return ::ros::WallTime::now().toSec(); }

}  // namespace

Eigen::Isometry3d isometryOf(const geometry_msgs::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();  // an unset orientation
  T.linear() = q.normalized().toRotationMatrix();
  return T;
}

geometry_msgs::Pose poseOf(const Eigen::Isometry3d& T) {
  geometry_msgs::Pose p;
  p.position.x = T.translation().x();
  p.position.y = T.translation().y();
  p.position.z = T.translation().z();
  const Eigen::Quaterniond q(T.rotation());
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
  return p;
}

std::vector<float> beamAltitudeAngles(const std::string& json) {
  std::vector<float> out;
  const size_t key = json.find("\"beam_altitude_angles\"");
  if (key == std::string::npos) return out;
  const size_t open = json.find('[', key);
  if (open == std::string::npos) return out;
  const size_t close = json.find(']', open);
  if (close == std::string::npos) return out;
  const char* p = json.c_str() + open + 1;
  const char* end = json.c_str() + close;
  while (p < end) {
    char* next = nullptr;
    const double v = std::strtod(p, &next);
    if (next == p) {
      ++p;
      continue;
    }
    if (!std::isfinite(v) || std::abs(v) > 90.0) return {};
    out.push_back(static_cast<float>(v));
    p = next;
  }
  return out;
}

namespace {

/// [s] the latest per-point time `t` (uint32 ns) of a cloud, 0 without one
/// (or a malformed one: the ingest says why).
double latestPointTime(const sensor_msgs::PointCloud2& c) {
  const sensor_msgs::PointField* ft = nullptr;
  for (const auto& f : c.fields)
    if (f.name == "t" && f.datatype == sensor_msgs::PointField::UINT32) ft = &f;
  if (!ft || c.point_step < ft->offset + 4) return 0.0;
  uint32_t latest = 0;
  for (uint32_t r = 0; r < c.height; ++r)
    for (uint32_t col = 0; col < c.width; ++col) {
      const size_t at = static_cast<size_t>(r) * c.row_step + static_cast<size_t>(col) * c.point_step + ft->offset;
      if (at + 4 > c.data.size()) return latest * 1e-9;
      uint32_t t;
      std::memcpy(&t, c.data.data() + at, 4);
      latest = std::max(latest, t);
    }
  return std::min(latest * 1e-9, 1.0);
}

}  // namespace

bool RosRobotOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(control_rate >= 1.0 && control_rate <= 1000.0)) return fail("control_rate must be in [1, 1000] Hz");
  if (!(sensor_timeout > 0.0 && sensor_timeout <= 60.0)) return fail("sensor_timeout must be in (0, 60] s");
  if (!(max_future >= 0.0)) return fail("max_future must be non-negative");

  if (!(sweep_duration >= 0.0 && sweep_duration <= 1.0)) return fail("sweep_duration must be in [0, 1] s");
  if (!(deskew_wait >= 0.0 && deskew_wait <= 5.0)) return fail("deskew_wait must be in [0, 5] s");
  if (topics.cloud.empty() || topics.odometry.empty() || topics.cmd_vel.empty())
    return fail("the cloud, odometry and cmd_vel topics must be named");
  if (frames.map.empty() || frames.odom.empty() || frames.body.empty() || frames.base.empty())
    return fail("the map, odom, body and base frames must be named");
  std::string w;
  if (!ingest.isValid(&w)) return fail("ingest: " + w);
  return true;
}

/// The ROS handles.
class RosRobot::Impl {
 public:
  ::ros::Subscriber cloud, odom, detections, dock_marker, estop, gripper_state, joints, lockstep, metadata;
  ::ros::Publisher cmd_vel;
  ::ros::ServiceClient grasp, release;
  std::unique_ptr<tf2_ros::Buffer> tf;
  std::unique_ptr<tf2_ros::TransformListener> listener;
  tf2_ros::StaticTransformBroadcaster static_tf;
};

RosRobot::RosRobot(::ros::NodeHandle& nh, const RobotModel& model, const RosRobotOptions& options)
    : options_(options), model_(model), impl_(std::make_unique<Impl>()), odom_(options.odometry) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("ros", why);
  Impl& h = *impl_;
  const RosTopics& t = options_.topics;
  h.tf = std::make_unique<tf2_ros::Buffer>();
  h.listener = std::make_unique<tf2_ros::TransformListener>(*h.tf, nh);
  h.cmd_vel = nh.advertise<geometry_msgs::Twist>(t.cmd_vel, 10);
  h.grasp = nh.serviceClient<std_srvs::Trigger>(t.grasp_service);
  h.release = nh.serviceClient<std_srvs::Trigger>(t.release_service);
  const auto nodelay = ::ros::TransportHints().tcpNoDelay();
  publishStaticTransforms();

  h.cloud = nh.subscribe<sensor_msgs::PointCloud2>(
      t.cloud, 4,
      [this](const sensor_msgs::PointCloud2ConstPtr& msg) {
        got_cloud_ = std::max<uint64_t>(got_cloud_, msg->header.stamp.toNSec());
        ++stats_.clouds;
        const double stamp = msg->header.stamp.toSec();
        if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.frames.lidar)
          return drop("unknown frame",
                      "cloud in frame '" + msg->header.frame_id + "', expected '" + options_.frames.lidar + "'");
        if (clock_started_ && stamp > clock_.now() + options_.max_future)
          return drop("from the future", "cloud stamped " + std::to_string(stamp - clock_.now()) + " s ahead");
        if (stamp <= last_cloud_stamp_) return drop("out of order", "cloud older than the one before");
        last_cloud_stamp_ = stamp;
        cloud_arrived_ = true;
        clouds_.push_back({msg, wallNow(), stamp + latestPointTime(*msg)});
      },
      ::ros::VoidConstPtr(), nodelay);

  h.odom = nh.subscribe<nav_msgs::Odometry>(
      t.odometry, 50,
      [this](const nav_msgs::OdometryConstPtr& msg) {
        got_odometry_ = std::max<uint64_t>(got_odometry_, msg->header.stamp.toNSec());
        ++stats_.odometry;
        if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.frames.odom)
          return drop("unknown frame",
                      "odometry in frame '" + msg->header.frame_id + "', expected '" + options_.frames.odom + "'");
        const double stamp = msg->header.stamp.toSec();
        if (clock_started_ && stamp > clock_.now() + options_.max_future)
          return drop("from the future", "odometry stamped " + std::to_string(stamp - clock_.now()) + " s ahead");
        const Eigen::Isometry3d T = isometryOf(msg->pose.pose);
        switch (odom_.add(stamp, T)) {
          case PoseBuffer::Added::kNotFinite: return drop("not finite", "odometry with a NaN or inf pose");
          case PoseBuffer::Added::kOutOfOrder: return drop("out of order", "odometry older than the one before");
          case PoseBuffer::Added::kJump:
            ++stats_.jumps;
            notice(odom_.lastJumpText() + ": scans across it are not mapped");
            publishStaticTransforms();
            break;
          case PoseBuffer::Added::kOk: break;
        }
        const Eigen::Isometry3d base = odom_.correction() * T * options_.frames.body_to_base;
        pose_ = {base.translation().x(), base.translation().y(), yawOf(base.rotation())};
        const double v = msg->twist.twist.linear.x, w = msg->twist.twist.angular.z;
        if (std::isfinite(v)) speed_ = v;
        if (options_.topics.joint_states.empty() && std::isfinite(w) && std::abs(speed_) > 0.05)
          steer_ = std::atan(model_.base.wheelbase * w / speed_);
        have_odom_ = true;
        odom_arrived_ = true;
      },
      ::ros::VoidConstPtr(), nodelay);

  h.detections = nh.subscribe<geometry_msgs::PoseArray>(
      t.detections, 10,
      [this](const geometry_msgs::PoseArrayConstPtr& msg) {
        got_detections_ = std::max<uint64_t>(got_detections_, msg->header.stamp.toNSec());
        ++stats_.detections;
        Eigen::Isometry3d to_map = Eigen::Isometry3d::Identity();
        if (msg->header.frame_id != options_.frames.map) {
          try {
            to_map = toIsometry(
                impl_->tf->lookupTransform(options_.frames.map, msg->header.frame_id, msg->header.stamp).transform);
          } catch (const std::exception& e) {
            return drop("unknown frame", std::string("detections: ") + e.what());
          }
        }
        for (const geometry_msgs::Pose& p : msg->poses) {
          const Eigen::Isometry3d T = to_map * isometryOf(p);
          if (!T.matrix().allFinite()) {
            drop("not finite", "a detection with a NaN or inf pose");
            continue;
          }
          TrolleyDetection d;
          d.pose = {T.translation().x(), T.translation().y(), yawOf(T.rotation())};
          const Vec2 rel = pose_.inverseTransform(d.pose.position());
          d.range = rel.norm();
          d.bearing = std::atan2(rel.y(), rel.x());
          detections_.push_back(d);
        }
      },
      ::ros::VoidConstPtr(), nodelay);

  if (!t.dock_marker.empty())
    h.dock_marker = nh.subscribe<geometry_msgs::PoseStamped>(
        t.dock_marker, 4,
        [this](const geometry_msgs::PoseStampedConstPtr& msg) {
          Eigen::Isometry3d to_base = Eigen::Isometry3d::Identity();
          if (!msg->header.frame_id.empty() && msg->header.frame_id != options_.frames.base) {
            try {
              to_base = toIsometry(
                  impl_->tf->lookupTransform(options_.frames.base, msg->header.frame_id, msg->header.stamp).transform);
            } catch (const std::exception& e) {
              return drop("unknown frame", std::string("dock marker: ") + e.what());
            }
          }
          const Eigen::Isometry3d T = to_base * isometryOf(msg->pose);
          if (!T.matrix().allFinite()) return drop("not finite", "a dock marker with a NaN or inf pose");
          ++stats_.dock_sightings;
          DockSighting d;
          d.dock_in_base = {T.translation().x(), T.translation().y(), yawOf(T.rotation())};
          d.range = T.translation().norm();
          dock_sighting_ = d;
          dock_sighting_stamp_ = msg->header.stamp.toSec();
        },
        ::ros::VoidConstPtr(), nodelay);

  h.estop = nh.subscribe<std_msgs::Bool>(t.estop, 2, [this](const std_msgs::BoolConstPtr& msg) {
    if (msg->data != estop_) notice(msg->data ? "e-stop pressed: the mission holds" : "e-stop released");
    estop_ = msg->data;
    updateHold();
  });
  // Lockstep: the Trigger answers say whether a trolley is held, in order
  // (this topic's messages may arrive after the next period's).
  if (t.gripper_state_int8)
    h.gripper_state = nh.subscribe<std_msgs::Int8>(t.gripper_state, 10, [this](const std_msgs::Int8ConstPtr& msg) {
      if (options_.pace != Pace::kLockstep) holding_ = msg->data == 1;
    });
  else
    h.gripper_state = nh.subscribe<std_msgs::String>(t.gripper_state, 10, [this](const std_msgs::StringConstPtr& msg) {
      if (options_.pace != Pace::kLockstep) holding_ = msg->data == "holding";
    });
  if (!t.lidar_metadata.empty())
    h.metadata = nh.subscribe<std_msgs::String>(t.lidar_metadata, 1, [this](const std_msgs::StringConstPtr& msg) {
      const std::vector<float> deg = beamAltitudeAngles(msg->data);
      if (deg.empty()) return drop("malformed", "LiDAR metadata without a beam_altitude_angles list");
      options_.ingest.beam_elevation.clear();
      for (float d : deg) options_.ingest.beam_elevation.push_back(d * static_cast<float>(M_PI / 180.0));
      notice("beam angles from the LiDAR's metadata: " + std::to_string(deg.size()) + " beams, " +
             std::to_string(deg.front()) + " to " + std::to_string(deg.back()) + " deg");
    });
  if (!t.joint_states.empty())
    h.joints =
        nh.subscribe<sensor_msgs::JointState>(t.joint_states, 10, [this](const sensor_msgs::JointStateConstPtr& m) {
          for (size_t i = 0; i < m->name.size() && i < m->position.size(); ++i)
            if (m->name[i] == options_.topics.steering_joint && std::isfinite(m->position[i])) steer_ = m->position[i];
        });
  if (options_.pace == Pace::kLockstep)
    h.lockstep = nh.subscribe<std_msgs::UInt64MultiArray>(
        t.lockstep, 100,
        [this](const std_msgs::UInt64MultiArrayConstPtr& msg) {
          if (msg->data.size() < 5) return drop("malformed", "lockstep message with fewer than 5 numbers");
          if (lockstep_started_ && msg->data[0] <= lockstep_period_) return;
          lockstep_period_ = msg->data[0];
          lockstep_stamp_ = msg->data[1] * 1e-9;
          expect_cloud_ = msg->data[2];
          expect_odometry_ = msg->data[3];
          expect_detections_ = msg->data[4];
          lockstep_started_ = true;
        },
        ::ros::VoidConstPtr(), nodelay);
  next_deadline_ = wallNow();
}

RosRobot::~RosRobot() {
  // Zero velocity on shutdown (the base's own watchdog covers a crash).
  if (impl_->cmd_vel) impl_->cmd_vel.publish(geometry_msgs::Twist());
  if (gripper_call_.valid()) gripper_call_.wait();
}

void RosRobot::refreshClock() {
  if (options_.pace == Pace::kLockstep) {
    if (lockstep_started_) clock_.set(lockstep_stamp_);
  } else {
    clock_.set(::ros::Time::now().toSec());
  }
  // The timeouts count on the robot's clock from the first data.
  if (!clock_started_ && have_odom_) {
    clock_started_ = true;
    started_ = last_odom_ = last_cloud_ = clock_.now();
  }
  if (odom_arrived_) last_odom_ = clock_.now();
  if (cloud_arrived_) last_cloud_ = clock_.now();
  odom_arrived_ = cloud_arrived_ = false;
}

void RosRobot::notice(const std::string& what) {
  notices_.push_back(what);
  ROS_INFO_STREAM("trolleybot: " << what);
}

std::vector<std::string> RosRobot::takeNotices() {
  std::vector<std::string> out;
  out.swap(notices_);
  return out;
}

void RosRobot::drop(const std::string& reason, const std::string& detail) {
  const long n = ++stats_.dropped[reason];
  const double now = wallNow();
  auto it = last_warned_.find(reason);
  if (it != last_warned_.end() && now - it->second < options_.warn_period) return;
  last_warned_[reason] = now;
  ROS_WARN_STREAM("trolleybot: dropped (" << reason << ", " << n << " so far): " << detail);
}

std::optional<Eigen::Isometry3d> RosRobot::lidarPoseAt(double t) const {
  const std::optional<Eigen::Isometry3d> body = odom_.at(t);
  if (!body) return std::nullopt;
  return *body * options_.frames.body_to_lidar;
}

void RosRobot::processClouds() {
  const double wall = wallNow();
  while (!clouds_.empty()) {
    const PendingCloud& front = clouds_.front();
    const sensor_msgs::PointCloud2ConstPtr msg = front.msg;
    const double stamp = msg->header.stamp.toSec();
    // De-skewing needs the odometry up to the sweep's last point (a little
    // extrapolation allowed); the cloud waits for it at most deskew_wait.
    const bool covered = odom_.newestTime() + options_.odometry.max_extrapolation >= front.sweep_end;
    if (!covered && wall - front.arrived < options_.deskew_wait && options_.pace == Pace::kRealtime) break;
    if (odom_.lastJump() >= stamp - options_.sweep_duration &&
        odom_.lastJump() <= stamp + 2 * options_.sweep_duration && odom_.jumps() > 0) {
      drop("across an odometry jump", "a cloud taken while the odometry jumped");
      clouds_.pop_front();
      continue;
    }
    CloudIngestResult r = cloudToScan(
        *msg, [this](double t) { return lidarPoseAt(t); }, options_.ingest);
    if (stats_.layout.empty() && r.layout.beams > 0) {
      stats_.layout = r.layout.describe();
      notice("LiDAR layout: " + stats_.layout);
    }
    if (!r.scan) {
      drop("malformed cloud", r.error);
    } else {
      if (r.non_finite > 0 && !r.layout.organized)
        drop("non-finite points", std::to_string(r.non_finite) + " in a cloud");
      if (r.deskew_skipped) drop("not de-skewed", "no odometry over the sweep");
      ++stats_.scans;
      scans_.push_back(std::move(*r.scan));
    }
    clouds_.pop_front();
  }
}

std::optional<Scan> RosRobot::pollScan() {
  if (scans_.empty()) return std::nullopt;
  Scan s = std::move(scans_.front());
  scans_.pop_front();
  return s;
}

std::vector<TrolleyDetection> RosRobot::detections() {
  std::vector<TrolleyDetection> out;
  out.swap(detections_);
  return out;
}

std::optional<DockSighting> RosRobot::dockSighting() {
  std::optional<DockSighting> out;
  out.swap(dock_sighting_);
  if (out && clock_.now() - dock_sighting_stamp_ > options_.sensor_timeout) return std::nullopt;  // stale
  return out;
}

void RosRobot::command(const Command& cmd) {
  last_cmd_ = hold_.empty() ? cmd : Command{};  // zero while holding, whatever the caller asks
  geometry_msgs::Twist tw;
  tw.linear.x = last_cmd_.v;
  tw.angular.z = options_.cmd_angle_instead_rotvel ? last_cmd_.steer
                                                   : last_cmd_.v * std::tan(last_cmd_.steer) / model_.base.wheelbase;
  impl_->cmd_vel.publish(tw);
  last_command_time_ = ::ros::Time::now().toSec();
}

GraspResult RosRobot::grasp() {
  std_srvs::Trigger srv;
  if (!impl_->grasp.call(srv)) return {false, "the grasp service " + options_.topics.grasp_service + " did not answer"};
  if (srv.response.success) holding_ = true;
  return {static_cast<bool>(srv.response.success), srv.response.message};
}

bool RosRobot::release() {
  std_srvs::Trigger srv;
  if (!impl_->release.call(srv)) return false;
  if (srv.response.success) holding_ = false;
  return srv.response.success;
}

void RosRobot::startGripper(bool grasp) {
  if (gripper_.state == GripperStatus::State::kRunning) return;
  gripper_grasping_ = grasp;
  if (options_.pace == Pace::kLockstep) {
    // Deterministic: the simulator serves the call while it waits for this period's command.
    if (grasp) {
      const GraspResult r = this->grasp();
      gripper_ = {r.success ? GripperStatus::State::kSucceeded : GripperStatus::State::kFailed, r.reason};
    } else {
      gripper_ = release() ? GripperStatus{GripperStatus::State::kSucceeded, ""}
                           : GripperStatus{GripperStatus::State::kFailed, "the release failed"};
    }
    return;
  }
  gripper_ = {GripperStatus::State::kRunning, ""};
  ::ros::ServiceClient client = grasp ? impl_->grasp : impl_->release;
  const std::string name = grasp ? options_.topics.grasp_service : options_.topics.release_service;
  gripper_call_ = std::async(std::launch::async, [client, name]() mutable {
    std_srvs::Trigger srv;
    if (!client.call(srv)) return std::pair<bool, std::string>{false, "the service " + name + " did not answer"};
    return std::pair<bool, std::string>{srv.response.success, srv.response.message};
  });
}

GripperStatus RosRobot::pollGripper() {
  if (gripper_.state == GripperStatus::State::kRunning && gripper_call_.valid() &&
      gripper_call_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    const auto [ok, message] = gripper_call_.get();
    gripper_ = {ok ? GripperStatus::State::kSucceeded : GripperStatus::State::kFailed, message};
    if (ok) holding_ = gripper_grasping_;
  }
  return gripper_;
}

void RosRobot::cancelGripper() {
  // A Trigger call cannot be taken back: its answer is dropped.
  if (gripper_.state == GripperStatus::State::kRunning) gripper_ = {};
}

std::string RosRobot::holdReason() const { return hold_; }

void RosRobot::updateHold() {
  const double now = clock_.now();
  std::string why;
  if (!clock_started_) return;
  if (estop_)
    why = "e-stop pressed";
  else if (now - last_odom_ > options_.sensor_timeout)
    why = "no odometry for " + std::to_string(static_cast<int>(1000 * std::min(now - last_odom_, 1e6))) + " ms";
  else if (now - last_cloud_ > options_.sensor_timeout && now - started_ > options_.sensor_timeout)
    why = "no LiDAR cloud for " + std::to_string(static_cast<int>(1000 * std::min(now - last_cloud_, 1e6))) + " ms";
  const bool was = !hold_.empty();
  hold_ = why;
  if (!why.empty() && !was) {
    ++stats_.holds;
    // Zero at once, not at the next command.
    impl_->cmd_vel.publish(geometry_msgs::Twist());
    if (why.rfind("e-stop", 0) != 0) notice(why + ": the robot holds until it returns");
  } else if (why.empty() && was && !estop_) {
    notice("sensors back: the mission goes on");
  }
}

bool RosRobot::waitForData(double timeout) {
  const double until = wallNow() + timeout;
  double next_kick = wallNow() + 0.2;
  while (::ros::ok() && wallNow() < until) {
    ::ros::getGlobalCallbackQueue()->callAvailable(::ros::WallDuration(0.01));
    const bool ready = have_odom_ && (options_.pace != Pace::kLockstep || lockstep_started_);
    // Lockstep: a simulator that announced its period before this node
    // listened waits for an answer to it; a zero command is one.
    if (!ready && options_.pace == Pace::kLockstep && wallNow() > next_kick) {
      impl_->cmd_vel.publish(geometry_msgs::Twist());
      next_kick = wallNow() + 0.5;
    }
    if (ready) {
      refreshClock();
      processClouds();
      updateHold();
      return true;
    }
  }
  return false;
}

PeriodPace pacePeriod(double deadline, double period, double now) {
  PeriodPace p;
  p.deadline = deadline + period;
  if (now > p.deadline + 1e-3) {
    p.overrun = true;
    p.deadline = now;
  }
  // Up to 1 ms late is no overrun, and no sleep either: a negative
  // ros::WallDuration sleeps for 136 years (its seconds go to
  // ros_wallsleep unsigned). Stop 51: the node stalled in that sleep and
  // ignored SIGINT whenever a period ended within a millisecond after its
  // deadline (RosDockMarker, one run in two on a loaded machine).
  p.sleep = std::max(0.0, p.deadline - now);
  return p;
}

void RosRobot::step() {
  ::ros::CallbackQueue& q = *::ros::getGlobalCallbackQueue();
  if (options_.pace == Pace::kLockstep) {
    const uint64_t want = lockstep_period_ + 1;
    const double until = wallNow() + options_.lockstep_timeout;
    auto ready = [&] {
      return lockstep_started_ && lockstep_period_ >= want && got_cloud_ >= expect_cloud_ &&
             got_odometry_ >= expect_odometry_ && got_detections_ >= expect_detections_;
    };
    while (::ros::ok() && !ready()) {
      q.callAvailable(::ros::WallDuration(0.002));
      if (wallNow() > until) {
        drop("lockstep timeout", "the simulator has not announced the next period");
        break;
      }
    }
  } else {
    // The period's deadline on the wall clock; a late period is counted, and
    // the next one starts now (never silently stretched).
    const PeriodPace pace = pacePeriod(next_deadline_, 1.0 / options_.control_rate, wallNow());
    next_deadline_ = pace.deadline;
    if (pace.overrun) ++stats_.overruns;
    if (pace.sleep > 0.0) ::ros::WallDuration(pace.sleep).sleep();
    const double start = wallNow();
    if (last_period_start_ > 0.0) stats_.period_wall_ms.push_back(1000.0 * (start - last_period_start_));
    last_period_start_ = start;
    q.callAvailable();
  }
  refreshClock();
  processClouds();
  updateHold();
}

void RosRobot::publishStaticTransforms() {
  auto stamped = [](const std::string& parent, const std::string& child, const Eigen::Isometry3d& T) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ::ros::Time::now();
    t.header.frame_id = parent;
    t.child_frame_id = child;
    const geometry_msgs::Pose p = poseOf(T);
    t.transform.translation.x = p.position.x;
    t.transform.translation.y = p.position.y;
    t.transform.translation.z = p.position.z;
    t.transform.rotation = p.orientation;
    return t;
  };
  // All in one message: /tf_static is latched per publisher, the newest message only.
  std::vector<geometry_msgs::TransformStamped> all;
  const RosFrames& f = options_.frames;
  if (options_.publish_map_to_odom) all.push_back(stamped(f.map, f.odom, odom_.correction()));
  if (options_.publish_body_to_base) all.push_back(stamped(f.body, f.base, f.body_to_base));
  if (options_.publish_body_to_lidar) all.push_back(stamped(f.body, f.lidar, f.body_to_lidar));
  if (!all.empty()) impl_->static_tf.sendTransform(all);
}

}  // namespace trolleybot::hw::ros
