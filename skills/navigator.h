#pragma once
/// Driving to a pose on the hybrid map (paper Sec. IV-D): Hybrid A* on the
/// band layer (unknown space blocks), the NMPC path follower each control
/// period, and re-planning — every `replan_period` the rest of the path is
/// checked against the newest map, and a path that is now blocked, a robot
/// off its path or stalled, gets a new plan (at most `max_replans`, then the
/// navigation fails with the reason). Holding a trolley, the footprint
/// reaches over the load. Deterministic: no clocks, only the map and the
/// state given. Also straight moves without planning (the final approach to
/// a handle, backing up).
///
/// With workers (setWorkers: the mission loop), every search runs on them,
/// on a snapshot of the map, and step() never waits for one: while the first
/// plan of a navigation is computed the navigation is kPlanning and the robot
/// holds still; while a re-plan is computed it holds still too (the path it
/// had is blocked, or it stalled, or it left it). A result is checked
/// against the current map before it is used: a path computed on an older
/// map that is blocked on this one is discarded and planned again. The
/// re-plan check itself is a search around the path's footprints on the
/// loop's thread (FreeSpace::pathBlocked: no checker is built).
/// Without workers (tools, tests of the skills) the same searches run inside
/// start() and step().

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "common/workers.h"
#include "skills/control/path_follower.h"
#include "skills/free_space.h"
#include "skills/planning/hybrid_astar.h"
#include "skills/target_options.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::skills {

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
  int map_version = -1;  ///< the map it was planned on (HybridMap::version)
  /// It touches something on that map already (a plan without margin, or
  /// through the cells round a robot standing in contact): no newer map is
  /// to blame for that, so it is not discarded as stale.
  bool blocked_when_planned = false;
};

/// One try of a search (of a request's candidates, or a re-plan).
struct PlanAttempt {
  PlanResult::Status status = PlanResult::Status::kNoPath;
  std::string reason;
  int64_t expansions = 0;
  int64_t searched = 0;  ///< expansions of every search the attempt ran (up to four: the margins, none)
  bool boxed_in = false;
  bool skipped = false;  ///< the candidate had no pose to try (no free pose, no viewpoint, too little clearance)
  /// Could not leave the start: blocked there, or boxed in (its corridor
  /// smaller than the goal's, or no path after a handful of expansions).
  /// No fault of the goal.
  bool trapped() const {
    return status == PlanResult::Status::kStartBlocked ||
           (status == PlanResult::Status::kNoPath && (boxed_in || (expansions > 0 && expansions < 100)));
  }
};

/// A goal of a navigation request. A request's candidates are tried in
/// order, off the control period; the first with a path is followed.
struct GoalCandidate {
  enum class Kind {
    kPose,          ///< goal.pose
    kFreePoseNear,  ///< the nearest free pose within [r_min, r_max] of `point` (FreeSpace::freePoseNear)
    kViewpoint,     ///< a pose that sees `point` (FreeSpace::viewpointNear)
  };
  Kind kind = Kind::kPose;
  NavigationGoal goal;  ///< the pose (kPose) and, for every kind, holding / any_heading / tight_goal / passable
  /// kPose: skipped when the footprint's clearance there is below this [m].
  double min_clearance = -std::numeric_limits<double>::infinity();
  Vec2 point{0.0, 0.0};
  double r_min = 0.0, r_max = 0.0;
  std::optional<double> heading;  ///< kFreePoseNear: the pose's heading (default: facing `point`)
  Vec2 from{0.0, 0.0};            ///< kViewpoint: the nearest to this among equally open ones
  /// kViewpoint: skipped when it lies within this of `avoid` [m] (the goal that failed).
  double avoid_radius = 0.0;
  Vec2 avoid{0.0, 0.0};
  bool unless_trapped = false;        ///< skipped when the try before it could not leave the start
  bool only_if_goal_blocked = false;  ///< tried only when the try before it found its goal blocked
};

/// What a request came to: the candidate followed (or -1) and every try.
struct RequestOutcome {
  int chosen = -1;
  PlannedPath path;                   ///< when chosen >= 0
  std::vector<PlanAttempt> attempts;  ///< per candidate, in order (skipped ones marked)

  double ms = 0.0;  ///< wall clock of the job (statistics only)
};

class Navigator {
 public:
  enum class Status { kIdle, kPlanning, kFollowing, kReached, kFailed };

  Navigator(const RobotModel& robot, const SkillsOptions& options);
  ~Navigator();
  /// Searches run on `workers` from now on (null: inside the calls).
  void setWorkers(Workers* workers);
  bool async() const { return workers_ != nullptr; }

  /// A navigation to the first of `candidates` with a path, planned from
  /// `robot` on `map`; `now` [s] starts the re-planning clock. With workers
  /// the navigation is kPlanning until the search is due and true is
  /// returned; without, false (and `reason()`) when no candidate has a path.
  bool start(const world_model::HybridMap& map, const Pose2& robot, const std::vector<GoalCandidate>& candidates,
             double now);
  /// start() with one goal pose.
  bool start(const world_model::HybridMap& map, const Pose2& robot, const NavigationGoal& goal, double now);
  /// Plans from `robot` to the goal on `map` without following it (on this
  /// thread): nothing (and `reason()`) when no path is found.
  std::optional<PlannedPath> computePath(const world_model::HybridMap& map, const Pose2& robot,
                                         const NavigationGoal& goal);
  /// computePath() on the workers (or at once without): take the result
  /// with takePath() when the ticket is due.
  Workers::Ticket<RequestOutcome> requestPath(const world_model::HybridMap& map, const Pose2& robot,
                                              const NavigationGoal& goal);
  /// The path of a request that is due (its id given here), or nothing and `reason()`.
  std::optional<PlannedPath> takePath(Workers::Ticket<RequestOutcome>& ticket);
  /// Follows `path` from now on; false (and `reason()`) when it was planned
  /// on an older map and is blocked on `map`. While a planned navigation is
  /// being followed (a path given before, not cancelled), the new path
  /// replaces the old one in the same navigation — a re-plan, its re-plan
  /// count and checks going on; otherwise a new navigation starts with it.
  bool follow(const world_model::HybridMap& map, const PlannedPath& path, const Pose2& robot, double now);
  /// The id of the path being followed (0: none given through follow()).
  int64_t followingId() const { return following_id_; }
  /// A straight move of `distance` [m] (negative: backwards) from `robot`,
  /// without planning and without a map check (the caller knows it is free).
  void startStraight(const Pose2& robot, double distance, bool holding);
  /// The final approach: straight along `goal`'s heading to `goal`, from
  /// the robot's projection on that line, with the tight tolerances a
  /// grasp needs (approach_position_tolerance), without a map check.
  void startApproach(const Pose2& robot, const Pose2& goal);
  /// One control period: takes in the results that are due, then the
  /// follower's command (zero while planning or re-planning).
  Status step(const world_model::HybridMap& map, const VehicleState& state, double now, ControlCommand* command);
  /// Stops the navigation and cancels its search in flight.
  void cancel();
  /// Ends a navigation that is following with kFailed and `why` (the
  /// executive's safety check stopped it for too long).
  void abort(const std::string& why);

  Status status() const { return status_; }
  /// Planning or following: step() has work to do.
  bool active() const { return status_ == Status::kPlanning || status_ == Status::kFollowing; }
  const std::string& reason() const { return reason_; }
  const std::vector<PathPose>& path() const { return path_; }
  int replans() const { return replans_; }
  /// Re-plans over the whole mission: the navigator's own (a blocked path,
  /// a stall) and new paths given to follow() during a navigation.
  int totalReplans() const { return replans_total_; }
  /// Results computed on an older map and discarded (blocked on the newer one).
  int staleResults() const { return stale_results_; }
  /// The status of the last search (kStartBlocked: the robot stands too near something to leave).
  PlanResult::Status lastPlanStatus() const { return last_.status; }
  /// The expansions of the last search.
  int64_t lastPlanExpansions() const { return last_.expansions; }
  /// The last search could not leave the start (PlanAttempt::trapped).
  bool lastPlanTrapped() const { return last_.trapped(); }
  /// The navigation failed before it had a path (its request found none).
  bool failedPlanning() const { return status_ == Status::kFailed && failed_planning_; }
  /// The candidate of the last request that is followed (-1: none, or
  /// still planning), and the request's tries.
  int chosenCandidate() const { return chosen_; }
  const std::vector<PlanAttempt>& attempts() const { return attempts_; }
  const NavigationGoal& goal() const { return goal_; }
  /// Wall-clock milliseconds of each plan (statistics only; nothing depends on it).
  const std::vector<double>& planningTimes() const { return plan_ms_; }
  /// Work units (expansions and checker builds) of each plan.
  const std::vector<int64_t>& planningWork() const { return plan_work_; }

  /// The geometry queries on `map` (FreeSpace), on this thread.
  const FreeSpace& freeSpace() const { return free_space_; }
  std::optional<Pose2> freePoseNear(const world_model::HybridMap& map, const Vec2& target, double r_min, double r_max,
                                    bool holding, const std::optional<double>& heading = std::nullopt) const {
    return free_space_.freePoseNear(map, target, r_min, r_max, holding, heading);
  }
  std::optional<Pose2> viewpointNear(const world_model::HybridMap& map, const Vec2& target, const Vec2& from,
                                     double r_min, double r_max, bool holding) const {
    return free_space_.viewpointNear(map, target, from, r_min, r_max, holding);
  }
  double clearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const {
    return free_space_.clearance(map, pose, holding);
  }
  double bodyClearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const {
    return free_space_.bodyClearance(map, pose, holding);
  }

 private:
  enum class Pending { kNone, kStart, kReplan };
  /// The searches of one request on `map` (any thread: reads only what
  /// the constructor set).
  RequestOutcome planRequest(const world_model::HybridMap& map, const Pose2& from,
                             const std::vector<GoalCandidate>& candidates, WorkMeter* meter) const;
  PlanAttempt planTo(const world_model::HybridMap& map, const Pose2& from, const NavigationGoal& goal, WorkMeter* meter,
                     PlannedPath* out) const;
  std::unique_ptr<HybridAStar> plannerFor(const world_model::HybridMap& map, const NavigationGoal& goal, double margin,
                                          bool escape, WorkMeter* meter) const;
  /// The request as a job on the workers, on a snapshot of `map`.
  Workers::Ticket<RequestOutcome> submitJob(const world_model::HybridMap& map, const Pose2& from,
                                            std::vector<GoalCandidate> candidates);
  /// A request's path (its id given) or nothing, recorded.
  std::optional<PlannedPath> pathOf(RequestOutcome r, int64_t work);
  /// Cancels the search in flight, if any: its result is never taken.
  void dropSearch();
  /// Runs a request now (without workers) or submits it.
  void submit(Pending kind, const world_model::HybridMap& map, const Pose2& from,
              std::vector<GoalCandidate> candidates);
  /// A request's result: followed, failed, or (stale and blocked) planned again.
  void apply(Pending kind, RequestOutcome r, const world_model::HybridMap& map, const Pose2& robot);
  void record(const RequestOutcome& r, int64_t work);
  bool replan(const world_model::HybridMap& map, const Pose2& robot, const std::string& why);
  std::shared_ptr<const world_model::HybridMap> snapshot(const world_model::HybridMap& map);
  void adopt(const PlannedPath& path);

  RobotModel robot_;
  SkillsOptions options_;
  FreeSpace free_space_;
  PathFollower follower_, holding_follower_, approach_follower_;
  PathFollower* active_ = nullptr;
  NavigationGoal goal_;
  std::vector<PathPose> path_;
  Status status_ = Status::kIdle;
  std::string reason_;
  int replans_ = 0;
  PlanAttempt last_;
  bool failed_planning_ = false;
  int chosen_ = -1;
  std::vector<PlanAttempt> attempts_;
  double next_check_ = 0.0;
  bool planned_ = false;
  Vec2 stall_from_{0, 0};
  double stall_since_ = 0.0;
  bool stall_reset_ = true;  ///< a planned path (re-planned when blocked), not a straight move
  std::vector<double> plan_ms_;
  std::vector<int64_t> plan_work_;
  int64_t paths_planned_ = 0;
  int64_t following_id_ = 0;
  int replans_total_ = 0;
  int stale_results_ = 0;
  int stale_in_row_ = 0;  ///< results discarded as stale one after the other (at most kMaxStaleInRow)
  // The search in flight (with workers).
  Workers* workers_ = nullptr;
  Pending pending_ = Pending::kNone;
  Workers::Ticket<RequestOutcome> ticket_;
  std::vector<GoalCandidate> pending_candidates_;
  std::string replan_why_;
  std::shared_ptr<const world_model::HybridMap> snapshot_;
};

const char* toString(Navigator::Status s);

}  // namespace trolleybot::skills
