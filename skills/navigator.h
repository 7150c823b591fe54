#pragma once
/// Driving to a pose on the hybrid map (paper Sec. IV-D): Hybrid A* on the
/// band layer (unknown space blocks), the NMPC path follower each control
/// period, and re-planning — every `replan_period` the rest of the path is
/// checked against the newest map, and a path that is now blocked, a robot
/// off its path or stalled, gets a new plan (at most `max_replans`, then the
/// navigation fails with the reason). Holding a trolley, the footprint
/// reaches over the load. Deterministic: no clocks, only the map and the
/// state given. Also straight moves without planning (the final approach to
/// a handle, backing up), and the search for a free goal pose near a point.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "skills/control/path_follower.h"
#include "skills/planning/hybrid_astar.h"
#include "skills/target_options.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::skills {

/// The footprint geometry of the robot, with the held load when `holding`.
VehicleGeometry vehicleGeometryOf(const RobotModel& robot, bool holding);

struct NavigationGoal {
  Pose2 pose;
  bool holding = false;            ///< plan for the footprint with the load
  std::vector<Polygon2> passable;  ///< areas taken as free (the trolley being approached)
  bool any_heading = false;        ///< a position goal (exploring): the path ends with any heading
  /// The caller chose the goal nearer something than the margin on purpose
  /// (a pre-grasp pose beside furniture): blocked at the full margin, it is
  /// tried at half of it. Other blocked goals fail (the caller finds another).
  bool tight_goal = false;
};

/// A path planned for a goal, not yet followed (ComputePathToPose's output,
/// FollowPath's input): the poses, the body's clearance along them on the
/// map it was planned on, and an id that tells one plan from the next.
struct PlannedPath {
  NavigationGoal goal;
  std::vector<PathPose> poses;
  std::vector<double> clearance;
  int64_t id = 0;
};

class Navigator {
 public:
  enum class Status { kIdle, kFollowing, kReached, kFailed };

  Navigator(const RobotModel& robot, const SkillsOptions& options);

  /// Plans from `robot` to the goal on `map`; false (and `reason()`) when
  /// no path is found. `now` [s] starts the re-planning clock.
  bool start(const world_model::HybridMap& map, const Pose2& robot, const NavigationGoal& goal, double now);
  /// Plans from `robot` to the goal on `map` without following it: what
  /// start() plans, for a tree that plans and follows in two nodes. Nothing
  /// (and `reason()`) when no path is found.
  std::optional<PlannedPath> computePath(const world_model::HybridMap& map, const Pose2& robot,
                                         const NavigationGoal& goal);
  /// Follows `path` from now on. While a planned navigation is being
  /// followed (a path given before, not cancelled), the new path replaces
  /// the old one in the same navigation — a re-plan, its re-plan count and
  /// checks going on; otherwise a new navigation starts with it.
  void follow(const PlannedPath& path, double now);
  /// The id of the path being followed (0: none given through follow()).
  int64_t followingId() const { return following_id_; }
  /// A straight move of `distance` [m] (negative: backwards) from `robot`,
  /// without planning and without a map check (the caller knows it is free).
  void startStraight(const Pose2& robot, double distance, bool holding);
  /// The final approach: straight along `goal`'s heading to `goal`, from
  /// the robot's projection on that line, with the tight tolerances a
  /// grasp needs (approach_position_tolerance), without a map check.
  void startApproach(const Pose2& robot, const Pose2& goal);
  /// One control period.
  Status step(const world_model::HybridMap& map, const VehicleState& state, double now, ControlCommand* command);
  void cancel();
  /// Ends a navigation that is following with kFailed and `why` (the
  /// executive's safety check stopped it for too long).
  void abort(const std::string& why);

  Status status() const { return status_; }
  const std::string& reason() const { return reason_; }
  const std::vector<PathPose>& path() const { return path_; }
  int replans() const { return replans_; }
  /// Re-plans over the whole mission: the navigator's own (a blocked path,
  /// a stall) and new paths given to follow() during a navigation.
  int totalReplans() const { return replans_total_; }
  /// The status of the last search (kStartBlocked: the robot stands too near something to leave).
  PlanResult::Status lastPlanStatus() const { return last_plan_status_; }
  /// The expansions of the last search.
  int64_t lastPlanExpansions() const { return last_plan_expansions_; }
  /// The last search could not leave the start: blocked there, or boxed in
  /// (its corridor smaller than the goal's, or no path after a handful of
  /// expansions). No fault of the goal.
  bool lastPlanTrapped() const {
    return last_plan_status_ == PlanResult::Status::kStartBlocked ||
           (last_plan_status_ == PlanResult::Status::kNoPath &&
            (last_plan_boxed_in_ || (last_plan_expansions_ > 0 && last_plan_expansions_ < 100)));
  }
  const NavigationGoal& goal() const { return goal_; }
  /// Wall-clock milliseconds of each plan (statistics only; nothing depends on it).
  const std::vector<double>& planningTimes() const { return plan_ms_; }

  /// The nearest pose to `target` within [r_min, r_max] whose footprint
  /// keeps the margin on `map`, facing `target` (or `heading` when given);
  /// nothing when none is free.
  std::optional<Pose2> freePoseNear(const world_model::HybridMap& map, const Vec2& target, double r_min, double r_max,
                                    bool holding, const std::optional<double>& heading = std::nullopt) const;
  /// A pose to look at `target` from (a frontier the robot could not drive
  /// to): within [r_min, r_max] of it, keeping the margin, facing it, with a
  /// line of sight to it over known free cells of the band layer. The most
  /// open such pose (clearance in 0.1 m steps, up to 0.6 m), the nearest to
  /// `from` among equally open ones; nothing when there is none.
  std::optional<Pose2> viewpointNear(const world_model::HybridMap& map, const Vec2& target, const Vec2& from,
                                     double r_min, double r_max, bool holding) const;
  /// The footprint's clearance at `pose` on `map` (negative: inside).
  double clearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const;
  /// The body rectangle's own clearance (HybridAStar::bodyClearance): what
  /// a straight move near obstacles checks, where the circles bulge.
  double bodyClearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const;

 private:
  std::unique_ptr<HybridAStar> plannerFor(const world_model::HybridMap& map, const NavigationGoal& goal, double margin,
                                          bool escape = false) const;
  bool plan(const world_model::HybridMap& map, const Pose2& from);
  bool planPath(const world_model::HybridMap& map, const Pose2& from, const NavigationGoal& goal, PlannedPath* out);
  void adopt(const PlannedPath& path);
  const HybridAStar& cachedPlanner(const world_model::HybridMap& map, bool holding) const;
  bool pathBlocked(const world_model::HybridMap& map, const Pose2& now) const;
  /// The (rear-axle) pose heading `yaw` whose footprint's middle is at `p`.
  Pose2 poseWithMiddleAt(const Vec2& p, double yaw, bool holding) const;

  RobotModel robot_;
  SkillsOptions options_;
  PathFollower follower_, holding_follower_, approach_follower_;
  PathFollower* active_ = nullptr;
  NavigationGoal goal_;
  std::vector<PathPose> path_;
  Status status_ = Status::kIdle;
  std::string reason_;
  int replans_ = 0;
  PlanResult::Status last_plan_status_ = PlanResult::Status::kFound;
  int64_t last_plan_expansions_ = 0;
  bool last_plan_boxed_in_ = false;
  double next_check_ = 0.0;
  bool planned_ = false;
  Vec2 stall_from_{0, 0};
  double stall_since_ = 0.0;
  bool stall_reset_ = true;  ///< a planned path (re-planned when blocked), not a straight move
  std::vector<double> plan_ms_;
  int64_t paths_planned_ = 0;
  int64_t following_id_ = 0;
  int replans_total_ = 0;
  // Cache of the planner for the map it was built on.
  mutable std::unique_ptr<HybridAStar> cached_;
  mutable int cached_scans_ = -1;
  mutable int cached_layouts_ = -1;
  mutable bool cached_holding_ = false;
};

const char* toString(Navigator::Status s);

}  // namespace trolleybot::skills
