#pragma once
/// hw::Robot over ROS 1 (docs/ros.md): the LiDAR's PointCloud2, the
/// odometry (FAST-LIO's /Odometry by default), the camera's detections as a
/// PoseArray, the base's cmd_vel, the gripper's Trigger services and state
/// topic, an e-stop. Messages are matched by stamp (a cloud is mapped with
/// the odometry interpolated at its stamp and de-skewed over its sweep);
/// malformed ones are dropped with a counted, rate-limited warning. The
/// executive sees only hw::Robot plus holdReason(): a thin layer, so that a
/// ROS 2 port is a second one.

#include <Eigen/Geometry>
#include <deque>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <geometry_msgs/Pose.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include "common/robot_model.h"
#include "hw/robot.h"
#include "hw/ros/cloud_ingest.h"
#include "hw/ros/pose_buffer.h"

namespace tf2_ros {
class Buffer;
class TransformListener;
}  // namespace tf2_ros

namespace trolleybot::hw::ros {

struct RosTopics {
  std::string cloud = "/ouster/points";
  std::string odometry = "/Odometry";
  std::string detections = "/trolleybot/detections";  ///< geometry_msgs/PoseArray, any frame
  /// geometry_msgs/PoseStamped: the dock's pose as the dock's marker
  /// detector (e.g. apriltag_ros) sees it, in any frame on the robot
  /// (transformed to base_link with tf at the stamp). Empty: not read.
  std::string dock_marker = "/trolleybot/dock_marker";
  std::string cmd_vel = "/cmd_vel";
  std::string estop = "/trolleybot/estop";       ///< std_msgs/Bool, true: halted
  std::string gripper_state = "/gripper/state";  ///< std_msgs/String "holding" (or Int8 1) = a trolley is held
  bool gripper_state_int8 = false;               ///< the state topic is std_msgs/Int8 codes (1 holding, else not)
  /// ouster-ros's metadata (std_msgs/String, JSON): its beam_altitude_angles
  /// [deg] become the rows' elevations. Empty: not read.
  std::string lidar_metadata = "/ouster/metadata";
  std::string grasp_service = "/gripper/grasp";  ///< std_srvs/Trigger
  std::string release_service = "/gripper/release";
  std::string joint_states;  ///< sensor_msgs/JointState with the steering joint; empty: from the odometry
  std::string steering_joint = "steering";
  std::string lockstep = "/trolleybot_sim/lockstep";  ///< std_msgs/UInt64MultiArray (lockstep pace only)
};

struct RosFrames {
  std::string map = "map";
  std::string odom = "camera_init";  ///< the odometry's parent frame (FAST-LIO: camera_init)
  std::string body = "body";         ///< the odometry's child frame (FAST-LIO: body, the IMU)
  std::string base = "base_link";    ///< on the floor, at the rear axle's centre
  std::string lidar = "os_lidar";    ///< the clouds' frame
  Eigen::Isometry3d body_to_base = Eigen::Isometry3d::Identity();   ///< base_link in body
  Eigen::Isometry3d body_to_lidar = Eigen::Isometry3d::Identity();  ///< os_lidar in body
};

/// How the robot's clock advances: the wall clock, or one control period
/// each time the simulator node says it has published the period's data.
enum class Pace { kRealtime, kLockstep };

struct RosRobotOptions {
  RosTopics topics;
  RosFrames frames;
  Pace pace = Pace::kRealtime;
  double control_rate = 20.0;             ///< [Hz] the loop's period on the wall clock
  double sensor_timeout = 0.5;            ///< [s] without a cloud or odometry the robot holds
  bool cmd_angle_instead_rotvel = false;  ///< angular.z is the steering angle, not v·tan(δ)/L
  double max_future = 0.5;                ///< [s] a stamp later than now + this is refused
  /// [s] a cloud waits until the odometry covers its sweep (its latest
  /// point's time) at most this long, then is mapped without de-skewing.
  double deskew_wait = 0.25;
  double sweep_duration = 0.1;    ///< [s] a cloud stamped this close to an odometry jump is not mapped
  double warn_period = 5.0;       ///< [s] of wall time between two warnings of one kind
  double lockstep_timeout = 5.0;  ///< [s] of wall time a lockstep period waits before it says so
  /// The static transforms the robot lacks (FAST-LIO publishes odom -> body
  /// itself): map -> odom (identity, then the jumps absorbed; off when a
  /// localiser publishes it), body -> base_link, body -> the LiDAR's frame.
  bool publish_map_to_odom = true, publish_body_to_base = true, publish_body_to_lidar = false;
  CloudIngestOptions ingest;
  PoseBufferOptions odometry;
  bool isValid(std::string* why) const;
};

/// What the bridge counted (the node's diagnostics and summary).
struct RosRobotStats {
  long clouds = 0, scans = 0, odometry = 0, detections = 0, dock_sightings = 0;
  std::map<std::string, long> dropped;  ///< by reason
  long overruns = 0;                    ///< control periods that ended late (realtime pace)
  std::vector<double> period_wall_ms;   ///< wall time between the starts of successive periods (realtime pace)
  long holds = 0;                       ///< sensor timeouts and e-stops
  int jumps = 0;
  std::string layout;  ///< the first cloud's layout
};

/// A pose message as a transform (an unset, all-zero orientation is the identity).
Eigen::Isometry3d isometryOf(const geometry_msgs::Pose& p);
/// A transform as a pose message.
geometry_msgs::Pose poseOf(const Eigen::Isometry3d& T);

/// The realtime pace's period (RosRobot::step): from the deadline just
/// passed and the wall clock now, the next deadline, how long to sleep until
/// it (never negative) and whether the period ran late (more than 1 ms past
/// its deadline: the next one starts now).
struct PeriodPace {
  double deadline = 0.0, sleep = 0.0;
  bool overrun = false;
};
PeriodPace pacePeriod(double deadline, double period, double now);

/// The `beam_altitude_angles` list [deg] of ouster-ros's metadata JSON
/// (empty when it has none or a value is out of [-90, 90]).
std::vector<float> beamAltitudeAngles(const std::string& json);

class RosRobot : public Robot {
 public:
  /// Subscribes and advertises on `nh`; throws InputError for invalid options.
  RosRobot(::ros::NodeHandle& nh, const RobotModel& model, const RosRobotOptions& options);
  ~RosRobot() override;

  // hw::Robot
  const Clock& clock() const override { return clock_; }
  Pose2 pose() const override { return pose_; }
  double speed() const override { return speed_; }
  double steeringAngle() const override { return steer_; }
  std::optional<Scan> pollScan() override;
  std::vector<TrolleyDetection> detections() override;
  /// The newest dock marker sighting not yet returned, if it is not older
  /// than sensor_timeout.
  std::optional<DockSighting> dockSighting() override;
  void command(const Command& cmd) override;
  GraspResult grasp() override;
  bool release() override;
  bool holdingTrolley() const override { return holding_; }
  void startGrasp() override { startGripper(true); }
  void startRelease() override { startGripper(false); }
  GripperStatus pollGripper() override;
  void cancelGripper() override;
  void step() override;

  /// Why the robot must hold now ("" when it need not): the e-stop, a
  /// sensor silent for longer than the timeout. The executive halts the
  /// tree and commands zero meanwhile.
  std::string holdReason() const;
  /// Waits (spinning) until odometry has arrived (and, in lockstep, the
  /// first period); false after `timeout` seconds of wall time.
  bool waitForData(double timeout);
  /// What happened that the mission should log (jumps, layouts, timeouts), oldest first; cleared.
  std::vector<std::string> takeNotices();
  const RosRobotStats& stats() const { return stats_; }
  /// [s] ROS time when the newest command was published.
  double lastCommandTime() const { return last_command_time_; }
  const RosRobotOptions& options() const { return options_; }
  /// The lidar's pose in the map frame at t (the odometry through the fixed transforms).
  std::optional<Eigen::Isometry3d> lidarPoseAt(double t) const;

 private:
  class Impl;
  void startGripper(bool grasp);
  void drop(const std::string& reason, const std::string& detail);
  void notice(const std::string& what);
  void refreshClock();
  void processClouds();
  void updateHold();
  void publishStaticTransforms();

  RosRobotOptions options_;
  RobotModel model_;
  std::unique_ptr<Impl> impl_;
  SimClock clock_;
  PoseBuffer odom_;
  Pose2 pose_;
  double speed_ = 0.0, steer_ = 0.0;
  bool have_odom_ = false, holding_ = false, estop_ = false;
  bool odom_arrived_ = false, cloud_arrived_ = false;  ///< since the last step (the timeouts run on the robot's clock)
  bool clock_started_ = false;
  double last_odom_ = -1e300, last_cloud_ = -1e300, started_ = 0.0;
  struct PendingCloud {
    sensor_msgs::PointCloud2ConstPtr msg;
    double arrived = 0.0;    ///< [s] wall clock
    double sweep_end = 0.0;  ///< [s] the stamp plus its latest point's time: the odometry must reach it
  };
  std::deque<PendingCloud> clouds_;
  std::deque<Scan> scans_;
  std::vector<TrolleyDetection> detections_;
  std::optional<DockSighting> dock_sighting_;
  double dock_sighting_stamp_ = 0.0;  ///< [s]
  double last_cloud_stamp_ = -1e300;
  std::string hold_, last_hold_;
  std::vector<std::string> notices_;
  std::map<std::string, double> last_warned_;
  RosRobotStats stats_;
  GripperStatus gripper_;
  std::future<std::pair<bool, std::string>> gripper_call_;
  bool gripper_grasping_ = false;
  Command last_cmd_;
  double last_command_time_ = 0.0;
  double next_deadline_ = 0.0, last_period_start_ = -1.0;
  // Lockstep: the newest period announced and the stamps of the cloud,
  // odometry and detections it published last (received ones: the same
  // stamps, dropped or not).
  uint64_t lockstep_period_ = 0;
  bool lockstep_started_ = false;
  uint64_t expect_cloud_ = 0, expect_odometry_ = 0, expect_detections_ = 0;
  uint64_t got_cloud_ = 0, got_odometry_ = 0, got_detections_ = 0;
  double lockstep_stamp_ = 0.0;
};

}  // namespace trolleybot::hw::ros
