#pragma once
/// The built-in deterministic simulator: a World, an Ouster-like LiDAR, a
/// kinematic bicycle base that stops at contact, a front camera, a gripper, a
/// dock and ground-truth coverage, behind the hw::Robot interface. The same
/// (world, options, seed, command sequence) gives the same scans and trajectory.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hw/robot.h"
#include "hw/sim/coverage.h"
#include "hw/sim/lidar.h"
#include "hw/sim/people.h"
#include "hw/sim/ray_caster.h"
#include "hw/sim/rng.h"
#include "hw/sim/sim_options.h"
#include "hw/sim/world.h"

namespace trolleybot::hw::sim {

struct TrolleyState {
  Pose2 pose;
  bool held = false;
  bool collected = false;  ///< released at the dock; removed from the floor
};

/// What the fault injection did (sim.faults), counted for the report and tests.
struct FaultCounts {
  int frames_dropped = 0;             ///< LiDAR frames lost in bursts
  int bursts = 0;                     ///< bursts begun
  int frames_frozen = 0;              ///< frames that repeated the previous one
  int frames_frozen_moved = 0;        ///< of those, the ones at another pose than the frame they repeat
  int false_positives = 0;            ///< camera detections of nothing
  int grasps_failed = 0;              ///< grasps that would have held and failed
  int slips = 0;                      ///< held trolleys that slipped out
  bool jumped = false;                ///< the odometry's jump happened
  double door_closed_at = -1.0;       ///< [s] when the door closed (-1: none closed)
  int door = -1;                      ///< which of World::doors closed
  std::string door_note;              ///< why none closed when one was due
  std::vector<int> trolleys_cut_off;  ///< trolleys the closed door left out of the robot's reach
  struct Move {
    int trolley = -1;
    double t = 0.0;
    Pose2 from, to;
  };
  std::vector<Move> moves;  ///< trolleys moved after they were seen
  long person_waits = 0;    ///< control steps someone waited for the robot
};

/// The robot touched something; it stopped at the contact.
struct CollisionEvent {
  double stamp = 0.0;
  Pose2 pose;
  PointClass with = PointClass::kNone;
  int trolley = -1;
};

/// Kinematic state of the bicycle base.
struct BaseState {
  Pose2 pose;          ///< rear-axle centre
  double v = 0.0;      ///< [m/s]
  double steer = 0.0;  ///< [rad]
};

class Simulator : public Robot {
 public:
  /// Throws InputError when the options are invalid or the start pose collides.
  Simulator(World world, SimOptions options, uint64_t seed);

  // hw::Robot
  const Clock& clock() const override { return clock_; }
  /// The odometry: ground truth, or with sim.faults its drifting report.
  Pose2 pose() const override { return odometry_on_ ? drift_.reported(base_.pose) : base_.pose; }
  double speed() const override { return base_.v; }
  double steeringAngle() const override { return base_.steer; }
  std::optional<Scan> pollScan() override;
  std::vector<TrolleyDetection> detections() override;
  std::optional<DockSighting> dockSighting() override;
  void command(const Command& cmd) override { command_ = cmd; }
  GraspResult grasp() override;
  bool release() override;
  bool holdingTrolley() const override { return held_ >= 0; }
  void step() override;

  // Ground truth, for evaluation and tests only.
  const World& world() const { return *world_; }
  const SimOptions& options() const { return options_; }
  const BaseState& baseState() const { return base_; }
  const std::vector<TrolleyState>& trolleys() const { return trolleys_; }
  /// The people walking through (sim.faults.people); empty without.
  std::vector<Person> people() const { return crowd_ ? crowd_->people() : std::vector<Person>{}; }
  int collectedCount() const;
  const std::vector<CollisionEvent>& collisions() const { return collisions_; }
  const FaultCounts& faultCounts() const { return fault_counts_; }
  /// The odometry's error now: the transform from the true map frame to the
  /// frame the mission's pose is in (identity without odometry faults).
  Pose2 odometryError() const { return drift_.error(); }
  /// The odometry starts again at identity where the base stands (a robot's
  /// odometry after a restart, run --resume --odometry-restarted): pose()
  /// reports the origin there, and drifts on from it with sim.faults.
  void restartOdometry() {
    drift_.restart(base_.pose);
    odometry_on_ = true;
  }
  const CoverageTracker& coverage() const { return *coverage_; }
  const std::vector<Pose2>& trajectory() const { return trajectory_; }
  /// The labelled scan behind the newest pollScan() result (nullptr before the first).
  const SimScan* lastScan() const { return last_scan_.get(); }
  const RayCaster& rayCaster() const { return *caster_; }
  const Lidar& lidar() const { return lidar_; }
  /// A scan from an arbitrary base pose, without advancing time or coverage.
  SimScan scanFrom(const Pose2& base_pose) const;
  /// Whether the robot footprint (and held trolley) at `base_pose` touches anything.
  bool collidesAt(const Pose2& base_pose, CollisionEvent* what = nullptr) const;
  /// One control period in which the base is placed at `pose` instead of being
  /// driven (scripted ground-truth sweeps). The move is refused, and the base
  /// stays, when the footprint at `pose` would touch anything. Returns whether it moved.
  bool stepTo(const Pose2& pose);
  /// Gripper point in the world for the current pose.
  Vec2 gripperPoint() const;

  /// The simulator's whole state (the mission journal): the clock, the base,
  /// the trolleys and the gripper, coverage, the trajectory and collisions,
  /// every random stream, the people, the door that closed, the faults'
  /// schedules and counts. loadState() expects a simulator built from the
  /// same world, options and seed (checked) and continues as the saved one
  /// would have, but for the scan in flight: the next one comes at the next
  /// LiDAR period (and a frozen driver has no frame to repeat yet).
  /// Throws InputError, naming the record and the field, for a state that
  /// does not fit.
  void saveState(ArchiveWriter& w) const;
  void loadState(ArchiveReader& r);

 private:
  void integrate(double dt);
  BaseState propagate(const BaseState& s, const Command& cmd, double dt) const;
  void refreshMovable();
  void takeScan();
  void finishStep();
  /// The faults of one step's end: the odometry's jump, a held trolley's slip.
  void stepFaults();
  /// A phantom detection in the camera's view (sim.faults.camera_false_positive), if one is drawn.
  std::optional<TrolleyDetection> falsePositive();
  /// Whether trolley `i` at `pose` would touch nothing (walls, furniture, the robot, other trolleys).
  bool trolleyFits(int i, const Pose2& pose) const;
  /// Whether any of `parts` touches a solid prism of the world below `top`
  /// (above the floor's 2 cm) or a trolley on the floor other than `skip`;
  /// `with` and `trolley` say what (collidesAt and trolleyFits).
  bool partsTouch(const std::vector<Polygon2>& parts, double top, int skip, PointClass* with, int* trolley) const;
  /// The next LiDAR burst, starting an exponential gap after `after` [s].
  void drawBurst(double after);
  /// The world's changes of one step: people walk, the door closes, a trolley seen a while ago is moved.
  void stepWorld();
  /// Closes one of the world's doors (sim.faults.door_close_time).
  void closeDoor();
  /// Moves trolley `i` to open floor 3–12 m away that the robot can reach; false when none was found.
  bool moveTrolley(int i);
  /// The robot's body and its load (when it holds one) with the base at `base_pose`, as floor polygons.
  std::vector<Polygon2> bodyAt(const Pose2& base_pose) const;
  /// Ground-truth routes for the base (moved trolleys' new places), built when first needed.
  const GroundTruthRouter& baseRouter();

  std::unique_ptr<World> world_;
  SimOptions options_;
  uint64_t seed_;
  SimClock clock_;
  std::unique_ptr<RayCaster> caster_;
  Lidar lidar_;
  std::unique_ptr<CoverageTracker> coverage_;
  BaseState base_;
  Command command_;
  std::vector<TrolleyState> trolleys_;
  int held_ = -1;
  Pose2 held_offset_;  ///< trolley pose in the base frame while held
  std::vector<CollisionEvent> collisions_;
  bool in_contact_ = false;
  std::vector<Pose2> trajectory_;
  int64_t steps_ = 0;
  int64_t scans_ = 0;
  int steps_per_scan_ = 2;
  std::unique_ptr<SimScan> last_scan_;
  bool scan_pending_ = false;
  Rng camera_rng_;
  // Fault injection (sim.faults): a stream per fault, so that switching one
  // on changes nothing else (not the sensors' noise, not the other faults).
  Rng jump_rng_, burst_rng_, frozen_rng_, phantom_rng_, grasp_rng_, slip_rng_, door_rng_, move_rng_;
  std::unique_ptr<Crowd> crowd_;               ///< people walking (sim.faults.people)
  std::unique_ptr<GroundTruthRouter> router_;  ///< the base's ground-truth routes (moveTrolley)
  std::vector<double> first_seen_;             ///< [s] per trolley: when the camera first saw it (-1: never)
  std::vector<bool> moved_;                    ///< per trolley: moved already
  bool odometry_on_ = false;
  OdometryDrift drift_;
  double burst_start_ = 0.0, burst_end_ = 0.0;  ///< [s] the next (or current) LiDAR burst
  std::optional<Scan> last_frame_;              ///< the last frame delivered (a frozen driver repeats it)
  std::optional<Scan> frozen_;                  ///< the repeat pollScan() returns now
  bool scan_lost_last_ = false;                 ///< the frame before was lost (a burst goes on)
  double slip_at_ = 0.0;                        ///< [s] when the held trolley slips out
  FaultCounts fault_counts_;
};

}  // namespace trolleybot::hw::sim
