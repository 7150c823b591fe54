#include "skills/navigator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

namespace trolleybot::skills {

const char* toString(Navigator::Status s) {
  switch (s) {
    case Navigator::Status::kIdle: return "idle";
    case Navigator::Status::kPlanning: return "planning";
    case Navigator::Status::kFollowing: return "following";
    case Navigator::Status::kReached: return "reached";
    case Navigator::Status::kFailed: return "failed";
  }
  return "?";
}

Navigator::Navigator(const RobotModel& robot, const SkillsOptions& options)
    : robot_(robot),
      options_(options),
      free_space_(robot, options.planning),
      follower_(vehicleGeometryOf(robot, false), nmpcOptionsFor(robot.base, options.nmpc), options.follower),
      holding_follower_(vehicleGeometryOf(robot, true), nmpcOptionsFor(robot.base, options.nmpc), options.follower),
      approach_follower_(vehicleGeometryOf(robot, false), nmpcOptionsFor(robot.base, options.nmpc), [&] {
        PathFollowerOptions o = options.follower;
        o.goal_position_tolerance = options.manipulation.approach_position_tolerance;
        o.goal_heading_tolerance = options.manipulation.approach_heading_tolerance;
        return o;
      }()) {}

Navigator::~Navigator() {
  // A job reads this navigator's options: it must have stopped first.
  ticket_.cancelAndWait();
}

void Navigator::dropSearch() {
  ticket_.cancel();
  pending_ = Pending::kNone;
}

void Navigator::setWorkers(Workers* workers) {
  ticket_.cancelAndWait();
  pending_ = Pending::kNone;
  workers_ = workers;
}

std::unique_ptr<HybridAStar> Navigator::plannerFor(const world_model::HybridMap& map, const NavigationGoal& goal,
                                                   double margin, bool escape, WorkMeter* meter) const {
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
  if (meter) meter->add(checkerWork(grid));
  return std::make_unique<HybridAStar>(grid, vehicleGeometryOf(robot_, goal.holding), o);
}

PlanAttempt Navigator::planTo(const world_model::HybridMap& map, const Pose2& from, const NavigationGoal& goal,
                              WorkMeter* meter, PlannedPath* out) const {
  const double margin = options_.planning.clearance_margin;
  int64_t searched = 0;  // over every search below (the request's budget)
  auto search = [&](const HybridAStar& p) {
    PlanResult x = p.plan(from, goal.pose, goal.any_heading, meter);
    searched += x.expansions;
    return x;
  };
  std::unique_ptr<HybridAStar> planner = plannerFor(map, goal, margin, false, meter);
  PlanResult r = search(*planner);
  // Too near something to keep the margin where it stands (after an
  // approach, beside a wall, holding a trolley just taken from beside a
  // table): leave no nearer to anything than it is, within escape_radius,
  // then with the full margin. (Planning the whole way with no margin took a
  // held trolley through a door at 1 mm.)
  bool escaping = false;  // the narrower margins below leave the start the same way
  if (r.status == PlanResult::Status::kStartBlocked) {
    planner = plannerFor(map, goal, margin, true, meter);
    r = search(*planner);
    escaping = r.status != PlanResult::Status::kStartBlocked;
  }
  // The body itself touches something in the map (a return at the
  // footprint's edge): with no margin, then with the cells within 10 cm of
  // where the robot stands taken as free — it stands there, so they are.
  auto withoutMargin = [&] {
    planner = plannerFor(map, goal, 0.0, false, meter);
    r = search(*planner);
    if (r.status != PlanResult::Status::kStartBlocked) return;
    NavigationGoal g = goal;
    const VehicleGeometry v = vehicleGeometryOf(robot_, goal.holding);
    g.passable.push_back(transformPolygon(from, rectanglePolygon({-v.rear_overhang - 0.1, -v.width / 2 - 0.1},
                                                                 {v.front_overhang + 0.1, v.width / 2 + 0.1})));
    planner = plannerFor(map, g, 0.0, false, meter);
    r = search(*planner);
  };
  if (r.status == PlanResult::Status::kStartBlocked) withoutMargin();
  if (r.status == PlanResult::Status::kNoPath || r.status == PlanResult::Status::kBudgetExhausted ||
      (r.status == PlanResult::Status::kGoalBlocked && goal.tight_goal)) {
    // A passage the path-cost oracle (at a fifth of the margin) saw but the
    // full margin does not fit, or a goal the caller chose nearer something
    // than the margin (a pre-grasp pose beside furniture): once more with
    // half of it (the follower keeps within a few centimetres; the
    // executive's safety check stays).
    std::unique_ptr<HybridAStar> narrow = plannerFor(map, goal, 0.5 * margin, escaping, meter);
    PlanResult n = search(*narrow);
    if (!n.found() && r.status != PlanResult::Status::kGoalBlocked) {
      // A door the robot drove in through can look narrower from inside
      // (its jambs seen up close): a fifth of the margin, the last try.
      narrow = plannerFor(map, goal, 0.2 * margin, escaping, meter);
      n = search(*narrow);
    }
    if (n.found()) {
      r = n;
      planner = std::move(narrow);
    }
  }
  // An escape that found no way on with any margin: no margin at all, the
  // last resort (the follower slows down near things; the safety check stays).
  if (escaping && !r.found() && r.status != PlanResult::Status::kGoalBlocked) withoutMargin();
  PlanAttempt a;
  a.status = r.status;
  a.reason = r.reason;
  a.expansions = r.expansions;
  a.searched = searched;
  a.boxed_in = r.start_boxed_in;
  if (!r.found()) return a;
  out->goal = goal;
  out->poses = r.path;
  // The body's clearance along the path, on the grid it was planned on: the
  // follower slows down where the path passes near something.
  out->clearance.resize(r.path.size());
  for (size_t i = 0; i < r.path.size(); ++i) out->clearance[i] = planner->bodyClearance(r.path[i].pose);
  out->map_version = map.version;
  return a;
}

RequestOutcome Navigator::planRequest(const world_model::HybridMap& map, const Pose2& from,
                                      const std::vector<GoalCandidate>& candidates, WorkMeter* meter) const {
  const auto t0 = std::chrono::steady_clock::now();
  RequestOutcome out;
  FreeSpace space(free_space_);  // this job's own checker, on this map
  space.setMeter(meter);
  // At most one attempt per candidate: `before` points into it, so it must
  // not reallocate.
  out.attempts.reserve(candidates.size());
  const PlanAttempt* before = nullptr;  // the last search tried
  const double budget = options_.navigation.request_budget * static_cast<double>(options_.planning.max_expansions);
  int64_t searched = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    if (meter && meter->cancelled()) break;
    const GoalCandidate& c = candidates[i];
    PlanAttempt skip;
    skip.skipped = true;
    NavigationGoal g = c.goal;
    // Past the budget only the candidates that are not a search to a given
    // pose are tried (a free pose near the goal, a viewpoint: cheap to find,
    // mostly near).
    if (c.kind == GoalCandidate::Kind::kPose && budget > 0.0 && static_cast<double>(searched) >= budget) {
      skip.reason = "the request's search budget is spent (" + std::to_string(searched) + " expansions)";
    } else if (c.unless_trapped && before && before->trapped()) {
      skip.reason = "the robot could not leave where it stands";
    } else if (c.only_if_goal_blocked && !(before && before->status == PlanResult::Status::kGoalBlocked)) {
      skip.reason = "the goal before it was not blocked";
    } else if (c.kind == GoalCandidate::Kind::kPose) {
      if (std::isfinite(c.min_clearance) && space.clearance(map, g.pose, g.holding) < c.min_clearance)
        skip.reason = "less clearance than " + std::to_string(c.min_clearance) + " m there";
    } else if (c.kind == GoalCandidate::Kind::kFreePoseNear) {
      const std::optional<Pose2> p = space.freePoseNear(map, c.point, c.r_min, c.r_max, g.holding, c.heading);
      if (p)
        g.pose = *p;
      else
        skip.reason = "no free pose within " + std::to_string(c.r_max) + " m";
    } else {
      const std::optional<Pose2> v = space.viewpointNear(map, c.point, c.from, c.r_min, c.r_max, g.holding);
      if (v && (v->position() - c.avoid).norm() >= c.avoid_radius)
        g.pose = *v;
      else
        skip.reason = "no viewpoint";
    }
    if (!skip.reason.empty()) {
      out.attempts.push_back(skip);
      continue;
    }
    PlannedPath path;
    out.attempts.push_back(planTo(map, from, g, meter, &path));
    before = &out.attempts.back();
    searched += before->searched;
    if (before->status == PlanResult::Status::kFound) {
      out.chosen = static_cast<int>(i);
      path.blocked_when_planned = space.pathBlocked(map, path.poses, from, g.holding).has_value();
      out.path = std::move(path);
      break;
    }
  }
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::shared_ptr<const world_model::HybridMap> Navigator::snapshot(const world_model::HybridMap& map) {
  // What a search reads: the band layer and the version (FreeSpace's key).
  if (!snapshot_ || snapshot_->version != map.version || snapshot_->layout_updates != map.layout_updates) {
    auto s = std::make_shared<world_model::HybridMap>();
    s->band = map.band;
    s->version = map.version;
    s->layout_updates = map.layout_updates;
    s->scans = map.scans;
    snapshot_ = std::move(s);
  }
  return snapshot_;
}

void Navigator::record(const RequestOutcome& r, int64_t work) {
  plan_ms_.push_back(r.ms);
  plan_work_.push_back(work);
  // The try to report: a search that failed says more than a goal whose
  // pose is blocked (a dock heading against a wall).
  const PlanAttempt* report = nullptr;
  for (const PlanAttempt& a : r.attempts) {
    if (a.skipped) continue;
    if (a.status == PlanResult::Status::kFound) {
      report = &a;
      break;
    }
    if (!report || report->status == PlanResult::Status::kGoalBlocked) report = &a;
  }
  if (report) {
    last_ = *report;
  } else {
    last_ = {};
    last_.skipped = true;
    last_.reason = r.attempts.empty() ? "no goal to plan to" : r.attempts.back().reason;
  }
  if (r.chosen < 0) reason_ = std::string("no path (") + toString(last_.status) + "): " + last_.reason;
}

void Navigator::submit(Pending kind, const world_model::HybridMap& map, const Pose2& from,
                       std::vector<GoalCandidate> candidates) {
  if (!workers_) {
    WorkMeter meter;
    RequestOutcome r = planRequest(map, from, candidates, &meter);
    pending_candidates_ = std::move(candidates);
    record(r, meter.done());
    apply(kind, std::move(r), map, from);
    return;
  }
  pending_candidates_ = candidates;
  ticket_ = submitJob(map, from, std::move(candidates));
  pending_ = kind;
  if (kind == Pending::kStart) status_ = Status::kPlanning;
}

void Navigator::apply(Pending kind, RequestOutcome r, const world_model::HybridMap& map, const Pose2& robot) {
  // Planned on an older map and blocked on this one (not on its own):
  // planned again, now — twice in a row at most (a map that changes faster
  // than a plan is computed then gets the re-plan checks on the way).
  constexpr int kMaxStaleInRow = 2;
  if (r.chosen >= 0 && r.path.map_version != map.version && !r.path.blocked_when_planned &&
      stale_in_row_ < kMaxStaleInRow && free_space_.pathBlocked(map, r.path.poses, robot, r.path.goal.holding)) {
    ++stale_results_;
    ++stale_in_row_;
    std::vector<GoalCandidate> again = pending_candidates_;
    submit(kind, map, robot, std::move(again));
    return;
  }
  attempts_ = r.attempts;
  // A re-plan asks for one candidate, the goal of the one chosen before:
  // its index in that request (0) is not the navigation's. The navigation
  // still goes to the candidate it chose (callers tell by it which goal
  // they reached: the dock or the pose near it, a viewpoint or the target).
  if (kind != Pending::kReplan) chosen_ = r.chosen;
  if (r.chosen < 0) {
    if (kind == Pending::kReplan) reason_ = replan_why_ + "; " + reason_;
    failed_planning_ = kind == Pending::kStart;
    status_ = Status::kFailed;
    return;
  }
  stale_in_row_ = 0;
  PlannedPath p = std::move(r.path);
  p.id = ++paths_planned_;
  goal_ = p.goal;  // the candidate's pose: re-plans go there
  adopt(p);
  status_ = Status::kFollowing;
}

bool Navigator::start(const world_model::HybridMap& map, const Pose2& robot,
                      const std::vector<GoalCandidate>& candidates, double now) {
  dropSearch();
  following_id_ = 0;
  goal_ = candidates.empty() ? NavigationGoal{} : candidates.front().goal;
  active_ = goal_.holding ? &holding_follower_ : &follower_;
  replans_ = 0;
  reason_.clear();
  failed_planning_ = false;
  chosen_ = -1;
  attempts_.clear();
  path_.clear();
  planned_ = true;
  next_check_ = now + options_.navigation.replan_period;
  status_ = Status::kPlanning;
  stale_in_row_ = 0;
  submit(Pending::kStart, map, robot, candidates);
  return status_ != Status::kFailed;
}

bool Navigator::start(const world_model::HybridMap& map, const Pose2& robot, const NavigationGoal& goal, double now) {
  GoalCandidate c;
  c.goal = goal;
  return start(map, robot, std::vector<GoalCandidate>{c}, now);
}

std::optional<PlannedPath> Navigator::computePath(const world_model::HybridMap& map, const Pose2& robot,
                                                  const NavigationGoal& goal) {
  GoalCandidate c;
  c.goal = goal;
  WorkMeter meter;
  return pathOf(planRequest(map, robot, {c}, &meter), meter.done());
}

Workers::Ticket<RequestOutcome> Navigator::requestPath(const world_model::HybridMap& map, const Pose2& robot,
                                                       const NavigationGoal& goal) {
  if (!workers_) throw std::logic_error("Navigator::requestPath needs workers (setWorkers)");
  GoalCandidate c;
  c.goal = goal;
  return submitJob(map, robot, {c});
}

Workers::Ticket<RequestOutcome> Navigator::submitJob(const world_model::HybridMap& map, const Pose2& from,
                                                     std::vector<GoalCandidate> candidates) {
  return workers_->submit<RequestOutcome>(options_.workers.planning_per_period,
                                          [this, snap = snapshot(map), from, cands = std::move(candidates)](
                                              WorkMeter& m) { return planRequest(*snap, from, cands, &m); });
}

std::optional<PlannedPath> Navigator::takePath(Workers::Ticket<RequestOutcome>& ticket) {
  const int64_t work = ticket.work();
  return pathOf(ticket.take(), work);
}

std::optional<PlannedPath> Navigator::pathOf(RequestOutcome r, int64_t work) {
  record(r, work);
  if (r.chosen < 0) return std::nullopt;
  r.path.id = ++paths_planned_;
  return r.path;
}

void Navigator::adopt(const PlannedPath& p) {
  path_ = p.poses;
  active_->setPath(path_, p.clearance);
  stall_reset_ = true;
}

bool Navigator::follow(const world_model::HybridMap& map, const PlannedPath& path, const Pose2& robot, double now) {
  if (path.map_version != map.version && !path.blocked_when_planned &&
      free_space_.pathBlocked(map, path.poses, robot, path.goal.holding)) {
    ++stale_results_;
    reason_ = "the path was planned on an older map and is blocked on the current one";
    return false;
  }
  const bool same_navigation = status_ == Status::kFollowing && planned_ && following_id_ > 0;
  dropSearch();  // the new path replaces a re-plan in flight
  if (!same_navigation) {
    goal_ = path.goal;
    active_ = goal_.holding ? &holding_follower_ : &follower_;
    replans_ = 0;
    reason_.clear();
    planned_ = true;
    next_check_ = now + options_.navigation.replan_period;
  }
  if (same_navigation) ++replans_total_;
  following_id_ = path.id;
  adopt(path);
  status_ = Status::kFollowing;
  return true;
}

void Navigator::startStraight(const Pose2& robot, double distance, bool holding) {
  dropSearch();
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
  dropSearch();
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
  if (!active()) return;
  dropSearch();
  status_ = Status::kFailed;
  failed_planning_ = false;
  reason_ = why;
}

void Navigator::cancel() {
  dropSearch();
  following_id_ = 0;
  status_ = Status::kIdle;
  path_.clear();
}

bool Navigator::replan(const world_model::HybridMap& map, const Pose2& robot, const std::string& why) {
  if (replans_ >= options_.navigation.max_replans) {
    reason_ = why + "; gave up after " + std::to_string(replans_) + " re-plans";
    status_ = Status::kFailed;
    failed_planning_ = false;
    return false;
  }
  ++replans_;
  ++replans_total_;
  replan_why_ = why;
  GoalCandidate c;
  c.goal = goal_;
  submit(Pending::kReplan, map, robot, {c});
  return status_ != Status::kFailed;
}

Navigator::Status Navigator::step(const world_model::HybridMap& map, const VehicleState& state, double now,
                                  ControlCommand* command) {
  *command = {};
  // Results that are due.
  if (pending_ != Pending::kNone && ticket_.due()) {
    const Pending kind = pending_;
    pending_ = Pending::kNone;
    const int64_t work = ticket_.work();
    RequestOutcome r = ticket_.take();
    record(r, work);
    apply(kind, std::move(r), map, state.pose);
  }
  // Planning the first path, or re-planning: the robot holds still.
  if (status_ != Status::kFollowing || pending_ != Pending::kNone) return status_;
  // No progress for stall_time while commanding motion: stuck (in contact,
  // or creeping at a speed the base does not move at).
  if (stall_reset_ || (state.pose.position() - stall_from_).norm() > 0.05) {
    stall_reset_ = false;
    stall_from_ = state.pose.position();
    stall_since_ = now;
  } else if (now - stall_since_ > options_.navigation.stall_time) {
    stall_since_ = now;
    if (!planned_) {
      reason_ = "no progress for " + std::to_string(options_.navigation.stall_time) + " s";
      status_ = Status::kFailed;
      failed_planning_ = false;
      return status_;
    }
    if (!replan(map, state.pose, "no progress") || pending_ != Pending::kNone) return status_;
  }
  if (planned_ && now >= next_check_) {
    // On this thread: a search around the path's footprints (no checker is built).
    next_check_ = now + options_.navigation.replan_period;
    const auto b = free_space_.pathBlocked(map, path_, state.pose, goal_.holding);
    const double horizon = options_.navigation.block_horizon;
    if (b && (horizon <= 0.0 || b->ahead_m <= horizon)) {
      char where[200];
      std::snprintf(
          where, sizeof where,
          "the path became blocked %.1f m ahead (the footprint at (%.2f, %.2f) %.2f m into an %s cell at (%.2f, %.2f))",
          b->ahead_m, b->circle.x(), b->circle.y(), b->overlap_m, b->unknown ? "unknown" : "occupied", b->obstacle.x(),
          b->obstacle.y());
      if (!replan(map, state.pose, where) || pending_ != Pending::kNone) return status_;
    }
  }
  FollowResult f = active_->update(state);
  switch (f.status) {
    case FollowResult::Status::kReached: status_ = Status::kReached; return status_;
    case FollowResult::Status::kFollowing: *command = f.command; return status_;
    default:
      if (!planned_) {
        reason_ = std::string("straight move ") + toString(f.status) + ": " + f.reason;
        status_ = Status::kFailed;
        failed_planning_ = false;
        return status_;
      }
      if (!replan(map, state.pose, std::string("follower ") + toString(f.status) + ": " + f.reason)) return status_;
      if (pending_ != Pending::kNone) return status_;  // holds still until the new path is due
      f = active_->update(state);
      *command = f.command;
      return status_;
  }
}

}  // namespace trolleybot::skills
