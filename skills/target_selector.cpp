#include "skills/target_selector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "skills/sop_problem.h"

namespace trolleybot::skills {

namespace {

PathCostOptions oracleOptions(const SkillsOptions& o) {
  PathCostOptions p;
  // The planner's narrowest try (a fifth of its margin): the oracle's cells
  // are coarse (0.2 m), and a door the planner fits through must not look
  // shut to it.
  p.clearance_margin = 0.2 * o.planning.clearance_margin;
  p.unknown_blocks = true;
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
  const bool in_separate_room = here && !here->corridor;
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
    c.target.group = !separate ? 4 : (in_separate_room && f.room == robot_room) ? 2 : 3;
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
  // Costs between the robot and the goals (the goals' footprint middles).
  if (oracle_version_ != map.version) {
    oracle_.setGrid(map.band);
    oracle_version_ = map.version;
  }
  std::vector<Vec2> points{in.robot.position()};
  for (const Candidate& c : cands) points.push_back(c.target.goal.position());
  std::vector<double> cost = oracle_.costMatrix(points, meter);
  if (meter && meter->cancelled()) return {};
  const size_t n0 = points.size();
  // Unreachable goals are dropped.
  std::vector<size_t> keep;
  for (size_t i = 1; i < n0; ++i) {
    if (std::isfinite(cost[i])) {
      keep.push_back(i);
      continue;
    }
    ++stats_.dropped_unreachable;
    const Target& t = cands[i - 1].target;
    if (t.kind == TargetKind::kProposal) stats_.dropped_proposals.push_back(t.id);
    if (t.kind == TargetKind::kTrolley) stats_.dropped_trolleys.push_back(t.id);
    if (t.kind == TargetKind::kFrontier) stats_.dropped_frontiers.push_back(t.point);
  }
  if (keep.empty()) {
    stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return {};
  }
  const size_t m = keep.size();
  std::vector<double> sub((m + 1) * (m + 1), 0.0);
  std::vector<size_t> idx{0};
  idx.insert(idx.end(), keep.begin(), keep.end());
  for (size_t a = 0; a <= m; ++a)
    for (size_t b = 0; b <= m; ++b) {
      const double c = cost[idx[a] * n0 + idx[b]];
      sub[a * (m + 1) + b] = std::isfinite(c) ? c : 1e6;  // reachable from the robot, not from each other: costly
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
  std::vector<int> tour = r.tour;
  if (!r.feasible() || tour.size() < 2) tour = warm;
  stats_.tour_cost = r.cost;
  last_tour_.clear();
  for (int node : tour)
    if (node > 0 && node <= static_cast<int>(m)) {
      last_tour_.push_back(cands[keep[node - 1] - 1].key);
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

Target TargetSelector::select(const SelectionInput& in, const FreeSpace& geometry, WorkMeter* meter) {
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = {};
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
  // The first of the TSP-PC tour over them.
  return firstOfTour(in, cands, meter, t0);
}

}  // namespace trolleybot::skills
