#include "skills/navigator.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace trolleybot::skills {

const char* toString(Navigator::Status s) {
  switch (s) {
    case Navigator::Status::kIdle: return "idle";
    case Navigator::Status::kFollowing: return "following";
    case Navigator::Status::kReached: return "reached";
    case Navigator::Status::kFailed: return "failed";
  }
  return "?";
}

VehicleGeometry vehicleGeometryOf(const RobotModel& robot, bool holding) {
  VehicleGeometry v = vehicleGeometryOf(robot.base);
  if (holding) {
    v.front_overhang = std::max(v.front_overhang, robot.gripper.offset + robot.gripper.load_length);
    v.width = std::max(v.width, robot.gripper.load_width);
  }
  return v;
}

Navigator::Navigator(const RobotModel& robot, const SkillsOptions& options)
    : robot_(robot),
      options_(options),
      follower_(vehicleGeometryOf(robot, false), nmpcOptionsFor(robot.base, options.nmpc), options.follower),
      holding_follower_(vehicleGeometryOf(robot, true), nmpcOptionsFor(robot.base, options.nmpc), options.follower),
      approach_follower_(vehicleGeometryOf(robot, false), nmpcOptionsFor(robot.base, options.nmpc), [&] {
        PathFollowerOptions o = options.follower;
        o.goal_position_tolerance = options.mission.approach_position_tolerance;
        o.goal_heading_tolerance = options.mission.approach_heading_tolerance;
        return o;
      }()) {}

std::unique_ptr<HybridAStar> Navigator::plannerFor(const world_model::HybridMap& map, const NavigationGoal& goal,
                                                   double margin, bool escape) const {
  OccupancyGrid2D grid = map.band;
  for (const Polygon2& area : goal.passable) {
    if (area.size() < 3) continue;
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x) {
        Cell& c = grid.cells[static_cast<size_t>(y) * grid.width + x];
        if (c != Cell::kFree && pointInPolygon(area, grid.center(x, y))) c = Cell::kFree;
      }
  }
  HybridAStarOptions o = options_.planning;
  o.clearance_margin = margin;
  o.escape_blocked_start = escape;
  return std::make_unique<HybridAStar>(grid, vehicleGeometryOf(robot_, goal.holding), o);
}

bool Navigator::planPath(const world_model::HybridMap& map, const Pose2& from, const NavigationGoal& goal,
                         PlannedPath* out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<HybridAStar> planner = plannerFor(map, goal, options_.planning.clearance_margin);
  PlanResult r = planner->plan(from, goal.pose, goal.any_heading);
  // Too near something to keep the margin where it stands (after an
  // approach, beside a wall, holding a trolley just taken from beside a
  // table): leave no nearer to anything than it is, within escape_radius,
  // then with the full margin. (Planning the whole way with no margin took a
  // held trolley through a door at 1 mm: office seed 1, 53 safety stops.)
  bool escaping = false;  // the narrower margins below leave the start the same way
  if (r.status == PlanResult::Status::kStartBlocked) {
    planner = plannerFor(map, goal, options_.planning.clearance_margin, true);
    r = planner->plan(from, goal.pose, goal.any_heading);
    escaping = r.status != PlanResult::Status::kStartBlocked;
  }
  // The body itself touches something in the map (a return at the
  // footprint's edge): with no margin, then with the cells within 10 cm of
  // where the robot stands taken as free — it stands there, so they are.
  auto withoutMargin = [&] {
    planner = plannerFor(map, goal, 0.0);
    r = planner->plan(from, goal.pose, goal.any_heading);
    if (r.status != PlanResult::Status::kStartBlocked) return;
    NavigationGoal g = goal;
    const VehicleGeometry v = vehicleGeometryOf(robot_, goal.holding);
    g.passable.push_back(transformPolygon(from, rectanglePolygon({-v.rear_overhang - 0.1, -v.width / 2 - 0.1},
                                                                 {v.front_overhang + 0.1, v.width / 2 + 0.1})));
    planner = plannerFor(map, g, 0.0);
    r = planner->plan(from, goal.pose, goal.any_heading);
  };
  if (r.status == PlanResult::Status::kStartBlocked) withoutMargin();
  if (r.status == PlanResult::Status::kNoPath || r.status == PlanResult::Status::kBudgetExhausted ||
      (r.status == PlanResult::Status::kGoalBlocked && goal.tight_goal)) {
    // A passage the path-cost oracle (at a fifth of the margin) saw but the full
    // margin does not fit, or a goal the caller chose nearer something than
    // the margin (a pre-grasp pose beside furniture, 1.4 mm short in the
    // terminal): once more with half of it (the follower keeps within a few
    // centimetres; the executive's safety check stays).
    std::unique_ptr<HybridAStar> narrow = plannerFor(map, goal, 0.5 * options_.planning.clearance_margin, escaping);
    PlanResult n = narrow->plan(from, goal.pose, goal.any_heading);
    if (!n.found() && r.status != PlanResult::Status::kGoalBlocked) {
      // A door the robot drove in through can look narrower from inside
      // (its jambs seen up close): a fifth of the margin, the last try.
      narrow = plannerFor(map, goal, 0.2 * options_.planning.clearance_margin, escaping);
      n = narrow->plan(from, goal.pose, goal.any_heading);
    }
    if (n.found()) {
      r = n;
      planner = std::move(narrow);
    }
  }
  // An escape that found no way on with any margin: no margin at all, the
  // last resort (the follower slows down near things; the safety check stays).
  if (escaping && !r.found() && r.status != PlanResult::Status::kGoalBlocked) withoutMargin();
  last_plan_status_ = r.status;
  last_plan_expansions_ = r.expansions;
  last_plan_boxed_in_ = r.start_boxed_in;
  plan_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  if (!r.found()) {
    reason_ = std::string("no path (") + toString(r.status) + "): " + r.reason;
    return false;
  }
  out->goal = goal;
  out->poses = r.path;
  // The body's clearance along the path, on the grid it was planned on: the
  // follower slows down where the path passes near something.
  out->clearance.resize(r.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) out->clearance[i] = planner->bodyClearance(r.path[i].pose);
  out->id = ++paths_planned_;
  return true;
}

bool Navigator::plan(const world_model::HybridMap& map, const Pose2& from) {
  PlannedPath p;
  if (!planPath(map, from, goal_, &p)) return false;
  adopt(p);
  return true;
}

void Navigator::adopt(const PlannedPath& p) {
  path_ = p.poses;
  active_->setPath(path_, p.clearance);
  stall_reset_ = true;
}

std::optional<PlannedPath> Navigator::computePath(const world_model::HybridMap& map, const Pose2& robot,
                                                  const NavigationGoal& goal) {
  PlannedPath p;
  if (!planPath(map, robot, goal, &p)) return std::nullopt;
  return p;
}

void Navigator::follow(const PlannedPath& path, double now) {
  const bool same_navigation = status_ == Status::kFollowing && planned_ && following_id_ > 0;
  if (!same_navigation) {
    goal_ = path.goal;
    active_ = goal_.holding ? &holding_follower_ : &follower_;
    replans_ = 0;
    reason_.clear();
    planned_ = true;
    next_check_ = now + options_.mission.replan_period;
  }
  if (same_navigation) ++replans_total_;
  following_id_ = path.id;
  adopt(path);
  status_ = Status::kFollowing;
}

bool Navigator::start(const world_model::HybridMap& map, const Pose2& robot, const NavigationGoal& goal, double now) {
  following_id_ = 0;
  goal_ = goal;
  active_ = goal.holding ? &holding_follower_ : &follower_;
  replans_ = 0;
  reason_.clear();
  planned_ = true;
  next_check_ = now + options_.mission.replan_period;
  if (!plan(map, robot)) {
    status_ = Status::kFailed;
    return false;
  }
  status_ = Status::kFollowing;
  return true;
}

void Navigator::startStraight(const Pose2& robot, double distance, bool holding) {
  stall_reset_ = true;
  goal_ = {};
  goal_.holding = holding;
  active_ = holding ? &holding_follower_ : &follower_;
  planned_ = false;
  replans_ = 0;
  reason_.clear();
  path_.clear();
  const int n = std::max(2, static_cast<int>(std::ceil(std::abs(distance) / 0.1)) + 1);
  const Vec2 dir(std::cos(robot.yaw), std::sin(robot.yaw));
  for (int i = 0; i < n; ++i) {
    const Vec2 p = robot.position() + dir * (distance * i / (n - 1));
    path_.push_back({{p.x(), p.y(), robot.yaw}, distance < 0.0 && i > 0});
  }
  goal_.pose = path_.back().pose;
  active_->setPath(path_);
  status_ = Status::kFollowing;
}

void Navigator::startApproach(const Pose2& robot, const Pose2& goal) {
  stall_reset_ = true;
  goal_ = {};
  goal_.pose = goal;
  active_ = &approach_follower_;
  planned_ = false;
  replans_ = 0;
  reason_.clear();
  path_.clear();
  const Vec2 along(std::cos(goal.yaw), std::sin(goal.yaw));
  const double distance = std::max(0.1, along.dot(goal.position() - robot.position()));
  const int n = std::max(2, static_cast<int>(std::ceil(distance / 0.1)) + 1);
  for (int i = 0; i < n; ++i) {
    const Vec2 p = goal.position() - along * (distance * (n - 1 - i) / (n - 1));
    path_.push_back({{p.x(), p.y(), goal.yaw}, false});
  }
  active_->setPath(path_);
  status_ = Status::kFollowing;
}

void Navigator::abort(const std::string& why) {
  if (status_ != Status::kFollowing) return;
  status_ = Status::kFailed;
  reason_ = why;
}

void Navigator::cancel() {
  following_id_ = 0;
  status_ = Status::kIdle;
  path_.clear();
}

bool Navigator::pathBlocked(const world_model::HybridMap& map, const Pose2& now) const {
  if (path_.empty()) return false;
  std::unique_ptr<HybridAStar> checker = plannerFor(map, goal_, 0.0);
  // From the path point nearest the robot on: a footprint that now touches
  // an obstacle (the margin is the planner's; touching is the check here).
  size_t nearest = 0;
  double best = 1e18;
  for (size_t i = 0; i < path_.size(); ++i) {
    const double d = (path_[i].pose.position() - now.position()).squaredNorm();
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  for (size_t i = nearest + 3; i < path_.size(); i += 2)
    if (checker->footprintClearance(path_[i].pose) < 0.0) return true;
  return false;
}

Navigator::Status Navigator::step(const world_model::HybridMap& map, const VehicleState& state, double now,
                                  ControlCommand* command) {
  *command = {};
  if (status_ != Status::kFollowing) return status_;
  auto replan = [&](const std::string& why) {
    if (replans_ >= options_.mission.max_replans) {
      reason_ = why + "; gave up after " + std::to_string(replans_) + " re-plans";
      status_ = Status::kFailed;
      return false;
    }
    ++replans_;
    ++replans_total_;
    if (!plan(map, state.pose)) {
      reason_ = why + "; " + reason_;
      status_ = Status::kFailed;
      return false;
    }
    return true;
  };
  // No progress for stall_time while commanding motion: stuck (in contact,
  // or creeping at a speed the base does not move at).
  if (stall_reset_ || (state.pose.position() - stall_from_).norm() > 0.05) {
    stall_reset_ = false;
    stall_from_ = state.pose.position();
    stall_since_ = now;
  } else if (now - stall_since_ > options_.mission.stall_time) {
    stall_since_ = now;
    if (!planned_) {
      reason_ = "no progress for " + std::to_string(options_.mission.stall_time) + " s";
      status_ = Status::kFailed;
      return status_;
    }
    if (!replan("no progress")) return status_;
  }
  if (planned_ && now >= next_check_) {
    next_check_ = now + options_.mission.replan_period;
    if (pathBlocked(map, state.pose) && !replan("the path became blocked")) return status_;
  }
  FollowResult f = active_->update(state);
  switch (f.status) {
    case FollowResult::Status::kReached: status_ = Status::kReached; return status_;
    case FollowResult::Status::kFollowing: *command = f.command; return status_;
    default:
      if (!planned_) {
        reason_ = std::string("straight move ") + toString(f.status) + ": " + f.reason;
        status_ = Status::kFailed;
        return status_;
      }
      if (!replan(std::string("follower ") + toString(f.status) + ": " + f.reason)) return status_;
      f = active_->update(state);
      *command = f.command;
      return status_;
  }
}

const HybridAStar& Navigator::cachedPlanner(const world_model::HybridMap& map, bool holding) const {
  if (!cached_ || cached_scans_ != map.version || cached_layouts_ != map.layout_updates || cached_holding_ != holding) {
    NavigationGoal g;
    g.holding = holding;
    cached_ = plannerFor(map, g, options_.planning.clearance_margin);
    cached_scans_ = map.version;
    cached_layouts_ = map.layout_updates;
    cached_holding_ = holding;
  }
  return *cached_;
}

double Navigator::clearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const {
  return cachedPlanner(map, holding).footprintClearance(pose);
}

double Navigator::bodyClearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const {
  return cachedPlanner(map, holding).bodyClearance(pose);
}

Pose2 Navigator::poseWithMiddleAt(const Vec2& p, double yaw, bool holding) const {
  // The pose is of the rear axle: the footprint's middle is at p.
  const VehicleGeometry v = vehicleGeometryOf(robot_, holding);
  const double mid = 0.5 * (v.front_overhang - v.rear_overhang);
  return {p.x() - mid * std::cos(yaw), p.y() - mid * std::sin(yaw), yaw};
}

std::optional<Pose2> Navigator::freePoseNear(const world_model::HybridMap& map, const Vec2& target, double r_min,
                                             double r_max, bool holding, const std::optional<double>& heading) const {
  const double margin = options_.planning.clearance_margin;
  const double step = std::max(0.1, map.band.resolution * 2);
  for (double r = r_min; r <= r_max + 1e-9; r += step) {
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * r / step)));
    for (int k = 0; k < n; ++k) {
      // Alternate sides from angle 0 so that the order is symmetric.
      const int j = (k % 2 == 0) ? k / 2 : -(k + 1) / 2;
      const double a = 2 * M_PI * j / n;
      const Vec2 p = target + r * Vec2(std::cos(a), std::sin(a));
      const double yaw = heading ? *heading : std::atan2(target.y() - p.y(), target.x() - p.x());
      const Pose2 pose = poseWithMiddleAt(p, yaw, holding);
      if (clearance(map, pose, holding) >= margin) return pose;
    }
  }
  return std::nullopt;
}

namespace {

/// Every cell on a–b is known free on `grid` (sampled every half cell),
/// but for the last `end_slack` metres before b (a frontier point borders
/// unknown space), where only occupied cells block.
bool clearSight(const OccupancyGrid2D& grid, const Vec2& a, const Vec2& b, double end_slack) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * grid.resolution))));
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const Cell c = grid.at(a + (b - a) * s);
    if (c == Cell::kOccupied || (c == Cell::kUnknown && (1.0 - s) * len > end_slack)) return false;
  }
  return true;
}

}  // namespace

std::optional<Pose2> Navigator::viewpointNear(const world_model::HybridMap& map, const Vec2& target, const Vec2& from,
                                              double r_min, double r_max, bool holding) const {
  const double margin = options_.planning.clearance_margin;
  const double step = std::max(0.1, map.band.resolution * 2);
  std::optional<Pose2> best;
  int best_open = -1;
  double best_dist = 0.0;
  for (double r = r_min; r <= r_max + 1e-9; r += step) {
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * r / step)));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      const Vec2 p = target + r * Vec2(std::cos(a), std::sin(a));
      if (map.band.at(p) != Cell::kFree) continue;
      const Pose2 pose = poseWithMiddleAt(p, std::atan2(target.y() - p.y(), target.x() - p.x()), holding);
      const double c = clearance(map, pose, holding);
      if (c < margin) continue;
      const int open = static_cast<int>(std::floor(std::min(c, 0.6) / 0.1 + 1e-9));
      const double dist = (p - from).norm();
      if (open < best_open || (open == best_open && dist >= best_dist)) continue;
      if (!clearSight(map.band, p, target, 0.3)) continue;
      best = pose;
      best_open = open;
      best_dist = dist;
    }
  }
  return best;
}

}  // namespace trolleybot::skills
