#include "skills/target_selector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "skills/planning/vehicle.h"
#include "skills/sop_problem.h"

namespace trolleybot::skills {

namespace {

/// TSP-PC move evaluations per selection unit: the solver does 0.8–3.7·10⁵
/// evaluations a millisecond on this machine (bench/tsp_bench's evals/ms, 12
/// to 80 targets, Held–Karp and local search; docs/PERFORMANCE.md), the
/// oracle ~1.6·10³ units (docs/mission_loop.md), so about 100 evaluations
/// cost what one unit does, within a factor of two either way.
constexpr int64_t kSolverEvaluationsPerUnit = 100;

PathCostOptions oracleOptions(const SkillsOptions& o) {
  PathCostOptions p;
  // The planner's narrowest try (a fifth of its margin): the oracle's cells
  // are coarse (0.2 m), and a door the planner fits through must not look
  // shut to it.
  p.clearance_margin = 0.2 * o.planning.clearance_margin;
  p.unknown_blocks = true;
  return p;
}

PathCostOptions tourOracleOptions(const SkillsOptions& o) {
  PathCostOptions p = oracleOptions(o);
  p.unknown_blocks = false;
  return p;
}

TspPcOptions solverOptions(const SkillsOptions& o) {
  TspPcOptions t;
  t.max_iterations = o.selection.tsp_iterations;
  t.time_limit = 0.0;  // reproducible: a kick count, never a clock
  t.seed = 1;
  return t;
}

}  // namespace

TargetSelector::TargetSelector(const RobotModel& robot, const SkillsOptions& options)
    : robot_(robot),
      options_(options),
      oracle_(vehicleGeometryOf(robot.base), oracleOptions(options)),
      tour_oracle_(vehicleGeometryOf(robot.base), tourOracleOptions(options)),
      solver_(solverOptions(options)) {}

Pose2 TargetSelector::graspPose(const Pose2& trolley) const {
  const Vec2 handle = trolley.transform({-robot_.gripper.handle_to_centre, 0.0});
  const Vec2 dir(std::cos(trolley.yaw), std::sin(trolley.yaw));
  const Vec2 base = handle - robot_.gripper.offset * dir;
  return {base.x(), base.y(), trolley.yaw};
}

Pose2 TargetSelector::preGraspPose(const Pose2& trolley) const {
  const Pose2 g = graspPose(trolley);
  const double d = options_.manipulation.pre_grasp_distance;
  return {g.x - d * std::cos(g.yaw), g.y - d * std::sin(g.yaw), g.yaw};
}

std::optional<Target> TargetSelector::trolleyInView(const SelectionInput& in) const {
  const world_model::HybridMap& map = *in.map;
  // A trolley in view: the goal at once (the nearest).
  if (!in.trolleys || !in.trolleys_wanted || in.trolleys_in_view.empty()) return std::nullopt;
  {
    const KnownTrolley* best = nullptr;
    for (const KnownTrolley& k : *in.trolleys) {
      if (k.state != KnownTrolley::State::kSeen || (in.memory && in.memory->trolleyPutOff(k.id, in.now))) continue;
      if (std::find(in.trolleys_in_view.begin(), in.trolleys_in_view.end(), k.id) == in.trolleys_in_view.end())
        continue;
      if (!best ||
          (k.pose.position() - in.robot.position()).norm() < (best->pose.position() - in.robot.position()).norm())
        best = &k;
    }
    if (best) {
      Target t;
      t.kind = TargetKind::kTrolley;
      t.point = best->pose.position();
      t.goal = preGraspPose(best->pose);
      t.id = best->id;
      t.room = map.roomAt(t.point);
      return t;
    }
  }
  return std::nullopt;
}

void TargetSelector::proposalCandidates(const SelectionInput& in, const FreeSpace& geometry,
                                        std::vector<Candidate>* out) {
  const world_model::HybridMap& map = *in.map;
  std::vector<Candidate>& cands = *out;
  // T1: proposals and confirmed trolleys not in view.
  const double d_range = robot_.camera.range;
  for (const world_model::TrackedProposal& p : map.proposals) {
    if (!in.proposals) break;
    if (p.state != world_model::ProposalState::kNew && p.state != world_model::ProposalState::kInspected) continue;
    if (in.memory && in.memory->proposalPutOff(p.id, in.now)) continue;
    if (in.memory && in.memory->proposalGivenUp(p.centroid)) {
      ++stats_.dropped_blacklisted;
      continue;
    }
    const Vec2 to_robot = in.robot.position() - p.centroid;
    const double dist = to_robot.norm();
    const Vec2 dir = dist > 1e-6 ? Vec2(to_robot / dist) : Vec2(1.0, 0.0);
    const double r = options_.targets.lambda2 * std::min(d_range, dist);
    // The viewpoint of Eq. 6 (r from the centroid towards the robot), or the
    // nearest free one around the proposal at about that distance; the
    // camera (at the gripper) faces the centroid.
    std::optional<Pose2> goal;
    const double cam = robot_.gripper.offset;
    for (double dr : {0.0, -0.5, 0.5, -1.0, 1.0}) {
      const double rr = std::max(1.0, r + dr);
      for (int k = 0; k <= 12 && !goal; ++k) {
        const int j = (k % 2 == 0) ? k / 2 : -(k + 1) / 2;
        // A second look (inspected) comes from a quarter turn around the proposal.
        const double a = std::atan2(dir.y(), dir.x()) + j * M_PI / 12 +
                         (p.state == world_model::ProposalState::kInspected ? M_PI / 2 : 0.0);
        const Vec2 at = p.centroid + rr * Vec2(std::cos(a), std::sin(a));
        const double yaw = std::atan2(p.centroid.y() - at.y(), p.centroid.x() - at.x());
        const Pose2 pose{at.x() - cam * std::cos(yaw), at.y() - cam * std::sin(yaw), yaw};
        // The camera must see the proposal from there: no wall or obstacle
        // of the map between them (up to its own cells, 0.6 m short of the
        // centroid). Without it a viewpoint behind a wall looked twice at
        // nothing and rejected a trolley.
        const Vec2 sight_end = p.centroid + std::min(0.6, 0.5 * rr) * Vec2(std::cos(a), std::sin(a));
        if (geometry.clearance(map, pose, false) >= options_.planning.clearance_margin &&
            lineOfSight(map.band, at, sight_end))
          goal = pose;
      }
      if (goal) break;
    }
    if (!goal) {
      ++stats_.dropped_no_goal;
      stats_.dropped_proposals.push_back(p.id);
      continue;
    }
    Candidate c;
    c.target.kind = TargetKind::kProposal;
    c.target.point = p.centroid;
    c.target.goal = *goal;
    c.target.id = p.id;
    c.target.room = map.roomAt(p.centroid);
    c.target.group = 1;
    c.key = "p" + std::to_string(p.id);
    cands.push_back(c);
  }
}

void TargetSelector::trolleyCandidates(const SelectionInput& in, std::vector<Candidate>* out) const {
  const world_model::HybridMap& map = *in.map;
  std::vector<Candidate>& cands = *out;
  if (in.trolleys && in.trolleys_wanted)
    for (const KnownTrolley& k : *in.trolleys) {
      if (k.state != KnownTrolley::State::kSeen || (in.memory && in.memory->trolleyPutOff(k.id, in.now))) continue;
      Candidate c;
      c.target.kind = TargetKind::kTrolley;
      c.target.point = k.pose.position();
      c.target.goal = preGraspPose(k.pose);
      c.target.id = k.id;
      c.target.room = map.roomAt(c.target.point);
      c.target.group = 1;
      c.key = "t" + std::to_string(k.id);
      cands.push_back(c);
    }
}

void TargetSelector::frontierCandidates(const SelectionInput& in, const FreeSpace& geometry,
                                        std::vector<Candidate>* out) {
  const world_model::HybridMap& map = *in.map;
  std::vector<Candidate>& cands = *out;
  auto blacklisted = [&](const Vec2& p) { return in.memory && in.memory->frontierGivenUp(p); };
  // T2-T4: frontier pieces, the nearest first (straight line), up to the cap.
  const int robot_room = map.roomAt(in.robot.position());
  const world_model::MapRoom* here = map.room(robot_room);
  const bool in_separate_room = here && (!here->corridor || options_.targets.corridor_first);
  std::vector<std::pair<double, int>> order;
  for (size_t i = 0; i < map.frontiers.size() && in.frontiers; ++i)
    order.push_back({(map.frontiers[i].target - in.robot.position()).norm(), static_cast<int>(i)});
  std::sort(order.begin(), order.end());
  int taken = 0;
  for (const auto& [dist, i] : order) {
    if (taken >= options_.selection.max_frontier_targets) break;
    const world_model::Frontier& f = map.frontiers[i];
    if (in.area && !in.area->empty() && !pointInPolygon(*in.area, f.target)) {
      ++stats_.outside_area;
      continue;
    }
    if (blacklisted(f.target)) {
      ++stats_.dropped_blacklisted;
      continue;
    }
    const std::optional<Pose2> goal =
        geometry.freePoseNear(map, f.target, 0.6, options_.selection.goal_search_radius, false);
    if (!goal) {
      ++stats_.dropped_no_goal;
      stats_.dropped_frontiers.push_back(f.target);
      continue;
    }
    Candidate c;
    c.target.kind = TargetKind::kFrontier;
    c.target.point = f.target;
    c.target.goal = *goal;
    c.target.id = i;
    c.target.room = f.room;
    const world_model::MapRoom* room = map.room(f.room);
    const bool separate = room && !room->corridor;
    c.target.group = (in_separate_room && f.room == robot_room) ? 2 : !separate ? 4 : 3;
    if (!options_.targets.rooms_before_corridors && c.target.group == 4) c.target.group = 3;
    if (!options_.targets.room_first && c.target.group == 2) c.target.group = 3;
    if (f.pocket_area >= 0.0 && f.pocket_area < options_.targets.pocket_area) c.target.group = 5;
    // Frontier keys: their cell (stable while the frontier stays).
    c.key = "f" + std::to_string(static_cast<long long>(std::floor(f.target.x() / 0.5))) + "," +
            std::to_string(static_cast<long long>(std::floor(f.target.y() / 0.5)));
    cands.push_back(c);
    ++taken;
  }
}

Target TargetSelector::firstOfTour(const SelectionInput& in, const std::vector<Candidate>& cands, WorkMeter* meter,
                                   std::chrono::steady_clock::time_point t0) {
  const world_model::HybridMap& map = *in.map;
  // The robot's costs to every goal (the goals' footprint middles) first:
  // which are reachable, and so which group comes first.
  updateOracle(map);
  const int64_t rows_before = oracle_.rowsComputed() + tour_oracle_.rowsComputed();
  std::vector<Vec2> goals;
  goals.reserve(cands.size());
  for (const Candidate& c : cands) goals.push_back(c.target.goal.position());
  const std::vector<double> from_robot = oracle_.costsFrom(in.robot.position(), goals, meter);
  if (meter && meter->cancelled()) return {};
  // Unreachable goals are dropped. `keep` holds indices into cands, plus one.
  std::vector<size_t> keep;
  for (size_t i = 1; i <= cands.size(); ++i) {
    if (std::isfinite(from_robot[i - 1])) {
      keep.push_back(i);
      continue;
    }
    recordUnreachable(cands[i - 1]);
  }
  // Without the later groups: the first group with a reachable target only.
  if (!options_.targets.later_groups_in_tour && !keep.empty()) {
    int first_group = 6;
    for (size_t i : keep) first_group = std::min(first_group, cands[i - 1].target.group);
    for (size_t i : keep)
      if (cands[i - 1].target.group != first_group) ++stats_.groups[cands[i - 1].target.group];
    keep.erase(
        std::remove_if(keep.begin(), keep.end(), [&](size_t i) { return cands[i - 1].target.group != first_group; }),
        keep.end());
  }
  // A receding horizon (targets.tour_horizon): the targets near the nearest only.
  if (options_.targets.tour_horizon > 0.0 && !keep.empty()) {
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i : keep) nearest = std::min(nearest, from_robot[i - 1]);
    keep.erase(std::remove_if(keep.begin(), keep.end(),
                              [&](size_t i) { return from_robot[i - 1] > nearest + options_.targets.tour_horizon; }),
               keep.end());
  }
  if (keep.empty()) {
    stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return {};
  }
  // The costs between the robot and the targets the tour runs through, and
  // only those: the later groups' rows were most of the work when every
  // candidate's were computed (the same numbers: the grid's shortest paths).
  const size_t m = keep.size();
  std::vector<Vec2> points{in.robot.position()};
  for (size_t i : keep) points.push_back(goals[i - 1]);
  const std::vector<double> cost = tourCosts(points, meter);
  if (meter && meter->cancelled()) return {};
  stats_.oracle_rows = static_cast<int>(oracle_.rowsComputed() + tour_oracle_.rowsComputed() - rows_before);
  std::vector<double> sub((m + 1) * (m + 1), 0.0);
  for (size_t a = 0; a <= m; ++a)
    for (size_t b = 0; b <= m; ++b) {
      const double c = cost[a * (m + 1) + b];
      sub[a * (m + 1) + b] = std::isfinite(c) ? c : 1e6;  // reachable from the robot, not from each other: costly
      if (a > 0 && std::isfinite(c)) sub[a * (m + 1) + b] *= options_.targets.later_legs_weight;
    }
  // The robot's own leg: what turning towards each target adds (a car-like
  // base; targets.first_leg_turn). The grid path knows no heading.
  if (options_.targets.first_leg_turn > 0.0) {
    // The planner's turning radius (its paths use steer_fraction of the limit).
    const VehicleGeometry v = vehicleGeometryOf(robot_.base);
    const double radius = v.wheelbase / std::tan(v.max_steer * options_.planning.steer_fraction);
    for (size_t b = 1; b <= m; ++b) {
      const Vec2 goal = points[b];
      const double extra = forwardTurnLength(in.robot, goal, radius) - (goal - in.robot.position()).norm();
      sub[b] += options_.targets.first_leg_turn * extra;
    }
  }
  std::vector<int> group(m);
  for (size_t k = 0; k < m; ++k) {
    group[k] = cands[keep[k] - 1].target.group;
    ++stats_.groups[group[k]];
  }
  stats_.targets = static_cast<int>(m);
  const SopProblem problem = groupedTargetsProblem(sub, group);
  // Warm start: the previous tour's targets that are still here, in their
  // order, then the new ones — repaired to the precedences by a stable sort
  // on the group.
  std::vector<int> warm{0};
  {
    std::vector<int> rest;
    std::vector<bool> used(m + 1, false);
    for (const std::string& key : last_tour_)
      for (size_t k = 0; k < m; ++k)
        if (!used[k + 1] && cands[keep[k] - 1].key == key) {
          warm.push_back(static_cast<int>(k + 1));
          used[k + 1] = true;
        }
    for (size_t k = 0; k < m; ++k)
      if (!used[k + 1]) warm.push_back(static_cast<int>(k + 1));
    std::stable_sort(warm.begin() + 1, warm.end(), [&](int a, int b) { return group[a - 1] < group[b - 1]; });
    if (problem.end >= 0) {
      warm.erase(std::remove(warm.begin(), warm.end(), problem.end), warm.end());
      warm.push_back(problem.end);
    }
  }
  std::string why;
  const TspPcResult r = solver_.solve(problem, isFeasibleTour(problem, warm, &why) ? &warm : nullptr);
  // The solve costs simulated time like the oracle's search: one selection
  // unit per kSolverEvaluationsPerUnit of its move evaluations.
  if (meter) meter->add(r.work / kSolverEvaluationsPerUnit);
  std::vector<int> tour = r.tour;
  if (!r.feasible() || tour.size() < 2) tour = warm;
  stats_.tour_cost = r.cost;
  next_tour_.clear();
  for (int node : tour)
    if (node > 0 && node <= static_cast<int>(m)) {
      next_tour_.push_back(cands[keep[node - 1] - 1].key);
      stats_.tour.push_back(cands[keep[node - 1] - 1].target);
    }
  int first = -1;
  for (int node : tour)
    if (node > 0 && node <= static_cast<int>(m)) {
      first = node;
      break;
    }
  stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (first < 0) return {};
  return cands[keep[first - 1] - 1].target;
}

void TargetSelector::commit() {
  last_tour_ = next_tour_;
  lite_ = lite_next_;
}

Target TargetSelector::select(const SelectionInput& in, const FreeSpace& geometry, WorkMeter* meter) {
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = {};
  // Until commit(), nothing carries over: the committed state, unchanged.
  next_tour_ = last_tour_;
  lite_next_ = lite_;
  // A trolley in view: the goal at once (the nearest).
  if (std::optional<Target> t = trolleyInView(in)) return *t;
  // T1: proposals and confirmed trolleys not in view; T2-T4: frontier pieces.
  std::vector<Candidate> cands;
  proposalCandidates(in, geometry, &cands);
  trolleyCandidates(in, &cands);
  frontierCandidates(in, geometry, &cands);
  if (cands.empty()) {
    stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return {};
  }
  // The first of the TSP-PC tour over them, or a baseline's choice.
  if (options_.targets.strategy == "tsppc") return firstOfTour(in, cands, meter, t0);
  return baselineChoice(in, cands, meter, t0);
}

void TargetSelector::updateOracle(const world_model::HybridMap& map) {
  if (oracle_version_ != map.version) {
    oracle_.setGrid(map.band);
    if (options_.selection.tour_through_unknown) tour_oracle_.setGrid(map.band);
    oracle_version_ = map.version;
  }
}

std::vector<double> TargetSelector::tourCosts(const std::vector<Vec2>& points, WorkMeter* meter) {
  if (!options_.selection.tour_through_unknown) return oracle_.costMatrix(points, meter);
  // The robot's row in the known space (what it can reach, and how far);
  // between targets, across the unknown too.
  std::vector<double> cost = tour_oracle_.costMatrix(points, meter);
  if (meter && meter->cancelled()) return cost;
  const std::vector<Vec2> targets(points.begin() + 1, points.end());
  const std::vector<double> from_robot = oracle_.costsFrom(points[0], targets, meter);
  const size_t n = points.size();
  for (size_t j = 1; j < n; ++j) {
    cost[j] = from_robot[j - 1];
    cost[j * n] = from_robot[j - 1];
  }
  return cost;
}

void TargetSelector::recordUnreachable(const Candidate& c) {
  ++stats_.dropped_unreachable;
  const Target& t = c.target;
  if (t.kind == TargetKind::kProposal) stats_.dropped_proposals.push_back(t.id);
  if (t.kind == TargetKind::kTrolley) stats_.dropped_trolleys.push_back(t.id);
  if (t.kind == TargetKind::kFrontier) stats_.dropped_frontiers.push_back(t.point);
}

Target TargetSelector::baselineChoice(const SelectionInput& in, const std::vector<Candidate>& cands, WorkMeter* meter,
                                      std::chrono::steady_clock::time_point t0) {
  const world_model::HybridMap& map = *in.map;
  const std::string& strategy = options_.targets.strategy;
  updateOracle(map);
  std::vector<Vec2> goals;
  for (const Candidate& c : cands) goals.push_back(c.target.goal.position());
  // One search from the robot gives every baseline its path costs (fael's
  // tour asks for the rest of the matrix itself).
  const std::vector<double> from_robot = oracle_.costsFrom(in.robot.position(), goals, meter);
  if (meter && meter->cancelled()) return {};
  std::vector<size_t> reach_t1, reach_frontier;
  for (size_t i = 0; i < cands.size(); ++i) {
    if (!std::isfinite(from_robot[i])) {
      recordUnreachable(cands[i]);
      continue;
    }
    (cands[i].target.group == 1 ? reach_t1 : reach_frontier).push_back(i);
    ++stats_.groups[cands[i].target.group];
  }
  stats_.targets = static_cast<int>(reach_t1.size() + reach_frontier.size());
  auto nearest = [&](const std::vector<size_t>& among) {
    int best = -1;
    for (size_t i : among)
      if (best < 0 || from_robot[i] < from_robot[static_cast<size_t>(best)]) best = static_cast<int>(i);
    return best;
  };
  int pick = -1;
  if (!reach_t1.empty()) {
    // The baselines know no proposals: pending ones and trolleys, the nearest first.
    pick = nearest(reach_t1);
  } else if (strategy == "frontier") {
    pick = nearest(reach_frontier);
  } else if (strategy == "greedy_seg") {
    // The segment the robot is in first (Holz et al.: finish the room), then the nearest anywhere.
    const int here = map.roomAt(in.robot.position());
    std::vector<size_t> mine;
    for (size_t i : reach_frontier)
      if (here != 0 && cands[i].target.room == here) mine.push_back(i);
    pick = nearest(mine.empty() ? reach_frontier : mine);
  } else if (strategy == "explore_lite") {
    pick = exploreLiteChoice(in, cands, reach_frontier);
  } else if (strategy == "fael") {
    pick = faelChoice(in, cands, reach_frontier, from_robot, meter);
    if (meter && meter->cancelled()) return {};
  }
  if (pick >= 0) stats_.tour_cost = from_robot[static_cast<size_t>(pick)];
  if (pick >= 0 && stats_.tour.empty()) stats_.tour.push_back(cands[static_cast<size_t>(pick)].target);
  stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (pick < 0) return {};
  return cands[static_cast<size_t>(pick)].target;
}

int TargetSelector::exploreLiteChoice(const SelectionInput& in, const std::vector<Candidate>& cands,
                                      const std::vector<size_t>& frontier_idx) {
  const world_model::HybridMap& map = *in.map;
  const ExploreLiteOptions& o = options_.targets.explore_lite;
  // Its frontiers are whole 8-connected clusters: the map's pieces (split
  // at split_length) joined again where their cells touch.
  const size_t n = map.frontiers.size();
  std::vector<size_t> parent(n);
  for (size_t i = 0; i < n; ++i) parent[i] = i;
  std::function<size_t(size_t)> root = [&](size_t i) { return parent[i] == i ? i : parent[i] = root(parent[i]); };
  {
    std::map<std::pair<int, int>, size_t> owner;
    const double res = map.band.resolution;
    for (size_t i = 0; i < n; ++i)
      for (const Vec2& c : map.frontiers[i].cells) {
        const int cx = static_cast<int>(std::floor((c.x() - map.band.origin.x()) / res));
        const int cy = static_cast<int>(std::floor((c.y() - map.band.origin.y()) / res));
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            auto it = owner.find({cx + dx, cy + dy});
            if (it != owner.end()) parent[root(it->second)] = root(i);
          }
        owner[{cx, cy}] = i;
      }
  }
  struct Cluster {
    int cells = 0;
    double min_distance = std::numeric_limits<double>::infinity();
    Vec2 sum{0.0, 0.0};
  };
  std::map<size_t, Cluster> clusters;
  for (size_t i = 0; i < n; ++i) {
    Cluster& k = clusters[root(i)];
    for (const Vec2& c : map.frontiers[i].cells) {
      ++k.cells;
      k.sum += c;
      k.min_distance = std::min(k.min_distance, (c - in.robot.position()).norm());
    }
  }
  const double band_res = map.band.resolution;
  const double ratio = band_res / o.resolution;  // its cells per cell of ours
  for (;;) {
    // Per cluster, the candidate piece whose target is nearest the cluster's centroid (explore_lite drives to the
    // centroid; ours must be a frontier cell with a free goal pose).
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity(), best_distance = 0.0;
    std::map<size_t, std::pair<int, double>> representative;  // cluster -> (candidate, distance to centroid)
    for (size_t i : frontier_idx) {
      const Target& t = cands[i].target;
      if (t.id < 0 || static_cast<size_t>(t.id) >= n) continue;
      const size_t r = root(static_cast<size_t>(t.id));
      const Cluster& k = clusters[r];
      if (k.cells * band_res < o.min_frontier_size) continue;
      bool black = false;
      for (const Vec2& b : lite_next_.blacklist)
        black = black || (b - t.point).norm() < options_.selection.blacklist_radius;
      if (black) continue;
      const Vec2 centroid = k.sum / std::max(1, k.cells);
      const double d = (t.point - centroid).norm();
      auto it = representative.find(r);
      if (it == representative.end() || d < it->second.second) representative[r] = {static_cast<int>(i), d};
    }
    for (const auto& [r, rep] : representative) {
      const Cluster& k = clusters[r];
      const double size = k.cells * ratio;
      const double cost = o.potential_scale * k.min_distance * o.resolution - o.gain_scale * size * o.resolution;
      if (cost < best_cost) {
        best_cost = cost;
        best = rep.first;
        best_distance = k.min_distance;
      }
    }
    if (best < 0) return -1;
    // Its progress timeout: the same goal, no nearer for progress_timeout: blacklisted, choose again.
    const Vec2 goal = cands[static_cast<size_t>(best)].target.point;
    LiteState& st = lite_next_;
    const bool same = st.has_goal && (goal - st.goal).norm() < options_.selection.blacklist_radius;
    if (!same || best_distance < st.best_distance) {
      st.last_progress = in.now;
      st.best_distance = best_distance;
    }
    st.goal = goal;
    st.has_goal = true;
    if (in.now - st.last_progress <= o.progress_timeout) return best;
    st.blacklist.push_back(goal);
    st.has_goal = false;
  }
}

int TargetSelector::viewpointGain(const world_model::HybridMap& map, const Vec2& p, WorkMeter* meter) const {
  const OccupancyGrid2D& g = map.band;
  const FaelOptions& o = options_.targets.fael;
  std::set<int64_t> seen;
  int64_t steps = 0;
  for (int k = 0; k < o.gain_rays; ++k) {
    const double a = 2.0 * M_PI * k / o.gain_rays;
    const Vec2 d(std::cos(a), std::sin(a));
    for (double r = 0.5 * g.resolution; r < o.gain_range; r += g.resolution) {
      ++steps;
      int ix = 0, iy = 0;
      if (!g.cellOf(p + r * d, &ix, &iy)) break;
      const Cell c = g.cells[static_cast<size_t>(iy) * g.width + ix];
      if (c == Cell::kOccupied) break;
      if (c == Cell::kUnknown) seen.insert(static_cast<int64_t>(iy) * g.width + ix);
    }
  }
  if (meter) meter->add(steps);
  return static_cast<int>(seen.size());
}

int TargetSelector::faelChoice(const SelectionInput& in, const std::vector<Candidate>& cands,
                               const std::vector<size_t>& frontier_idx, const std::vector<double>& from_robot,
                               WorkMeter* meter) {
  if (frontier_idx.empty()) return -1;
  const world_model::HybridMap& map = *in.map;
  const FaelOptions& o = options_.targets.fael;
  const size_t m = frontier_idx.size();
  std::vector<double> gain(m);
  // At least 1: a viewpoint that sees no unknown cell still has its frontier (nearer ones first, then).
  for (size_t k = 0; k < m; ++k)
    gain[k] = std::max(1, viewpointGain(map, cands[frontier_idx[k]].target.goal.position(), meter));
  // Travel times: the robot (node 0) and the viewpoints (1..m).
  std::vector<Vec2> points{in.robot.position()};
  for (size_t i : frontier_idx) points.push_back(cands[i].target.goal.position());
  std::vector<double> cost = tourCosts(points, meter);
  if (meter && meter->cancelled()) return -1;
  const size_t n = m + 1;
  const double v = robot_.base.max_speed;
  const double yaw_rate = v * std::tan(robot_.base.max_steer) / robot_.base.wheelbase;
  auto time = [&](size_t a, size_t b) {
    double c = a == 0 ? from_robot[frontier_idx[b - 1]] : cost[a * n + b];
    if (!std::isfinite(c)) c = 1e4;  // reachable from the robot, not from each other: costly
    double t = c / v;
    if (a == 0) {
      // The heading term of the first leg: the turn to face the viewpoint.
      const Vec2 to = points[b] - points[0];
      const double turn = std::abs(std::remainder(std::atan2(to.y(), to.x()) - in.robot.yaw, 2.0 * M_PI));
      t = std::max(t, turn / yaw_rate);
    }
    return t;
  };
  auto value = [&](const std::vector<size_t>& tour) {
    double t = 0.0, sum = 0.0;
    size_t at = 0;
    for (size_t node : tour) {
      t += time(at, node);
      sum += gain[node - 1] * std::exp(-o.lambda * t);
      at = node;
    }
    return sum;
  };
  // Greedy: the next viewpoint adding the most, then 2-opt on the whole value.
  std::vector<size_t> tour;
  {
    std::vector<bool> used(n, false);
    size_t at = 0;
    double t = 0.0;
    for (size_t step = 0; step < m; ++step) {
      size_t best = 0;
      double best_gain = -1.0, best_t = 0.0;
      for (size_t b = 1; b < n; ++b) {
        if (used[b]) continue;
        const double tb = t + time(at, b);
        const double g = gain[b - 1] * std::exp(-o.lambda * tb);
        if (g > best_gain) {
          best_gain = g;
          best = b;
          best_t = tb;
        }
      }
      used[best] = true;
      tour.push_back(best);
      at = best;
      t = best_t;
    }
  }
  double best_value = value(tour);
  for (int pass = 0; pass < o.two_opt_passes; ++pass) {
    bool improved = false;
    for (size_t i = 0; i + 1 < tour.size(); ++i)
      for (size_t j = i + 1; j < tour.size(); ++j) {
        std::reverse(tour.begin() + static_cast<long>(i), tour.begin() + static_cast<long>(j) + 1);
        const double val = value(tour);
        if (val > best_value + 1e-9) {
          best_value = val;
          improved = true;
        } else {
          std::reverse(tour.begin() + static_cast<long>(i), tour.begin() + static_cast<long>(j) + 1);
        }
      }
    if (meter) meter->add(static_cast<int64_t>(tour.size() * tour.size() * tour.size()));
    if (!improved) break;
  }
  for (size_t node : tour) stats_.tour.push_back(cands[frontier_idx[node - 1]].target);
  return static_cast<int>(frontier_idx[tour.front() - 1]);
}

}  // namespace trolleybot::skills
