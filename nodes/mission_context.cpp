#include "nodes/mission_context.h"

#include <cstdio>

namespace trolleybot::nodes {

MissionContext::MissionContext(hw::Robot& r, const RobotModel& m, const world_model::WorldModelOptions& wm,
                               const skills::SkillsOptions& s, const MissionInputs& in)
    : robot(r), model(m), skills(s), inputs(in), mapper(wm, m), trolleys(s.mission), selector(m, s), navigator(m, s) {}

bool MissionContext::frontierNear(const Vec2& p, double r) const {
  for (const world_model::Frontier& f : mapper.map().frontiers)
    for (const Vec2& c : f.cells)
      if ((c - p).norm() < r) return true;
  return false;
}

int MissionContext::openFrontiers() const {
  int n = 0;
  for (const world_model::Frontier& f : mapper.map().frontiers) {
    if (!inputs.area.empty() && !pointInPolygon(inputs.area, f.target)) continue;
    bool black = false;
    for (const Vec2& b : blacklist) black = black || (b - f.target).norm() < skills.mission.blacklist_radius;
    n += !black;
  }
  return n;
}

int MissionContext::pendingProposals() const {
  int n = 0;
  for (const world_model::TrackedProposal& p : mapper.map().proposals) {
    if (p.state != world_model::ProposalState::kNew && p.state != world_model::ProposalState::kInspected) continue;
    bool black = false;
    for (const Vec2& b : proposal_blacklist) black = black || (b - p.centroid).norm() < skills.mission.blacklist_radius;
    n += !black;
  }
  return n;
}

namespace {

/// Counts one more at p in `places` (places within `radius` are one); returns the count there.
int countAt(std::vector<std::pair<Vec2, int>>* places, const Vec2& p, double radius) {
  for (auto& [at, n] : *places)
    if ((at - p).norm() < radius) return ++n;
  places->push_back({p, 1});
  return 1;
}

/// The count at p in `places` (places within `radius` are one), or 0.
int countNear(const std::vector<std::pair<Vec2, int>>& places, const Vec2& p, double radius) {
  for (const auto& [at, n] : places)
    if ((at - p).norm() < radius) return n;
  return 0;
}

}  // namespace

int MissionContext::recordFailure(const Vec2& p) { return countAt(&failures, p, skills.mission.blacklist_radius); }

int MissionContext::recordFrontierVisit(const Vec2& p) {
  return countAt(&frontier_visits, p, skills.mission.blacklist_radius);
}

int MissionContext::frontierRetries(const Vec2& p) const {
  return countNear(frontier_retries, p, skills.mission.blacklist_radius);
}

void MissionContext::recordFrontierRetry(const Vec2& p) {
  countAt(&frontier_retries, p, skills.mission.blacklist_radius);
}

void MissionContext::clearFailures(const Vec2& p) {
  for (auto& [at, n] : failures)
    if ((at - p).norm() < skills.mission.blacklist_radius) n = 0;
}

void MissionContext::log(const std::string& what) { events.push_back({now, what}); }

Polygon2 MissionContext::trolleyFootprint(const Pose2& pose, double margin) const {
  // The load's box: from the handle forward load_length, load_width wide.
  const GripperModel& g = model.gripper;
  const double back = g.handle_to_centre + margin, front = g.load_length - g.handle_to_centre + margin;
  return transformPolygon(pose,
                          rectanglePolygon({-back, -g.load_width / 2 - margin}, {front, g.load_width / 2 + margin}));
}

}  // namespace trolleybot::nodes
