#include "nodes/mission_context.h"

#include "nodes/node_services.h"

namespace trolleybot::nodes {

double MotionHistory::stillSince(double radius) const {
  if (samples_.empty()) return -1.0;
  const Vec2& here = samples_.back().second;
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it)
    if ((it->second - here).norm() > radius) return it->first;
  return samples_.front().first;
}

MissionContext::MissionContext(hw::Robot& r, const RobotModel& m, const world_model::WorldModelOptions& wm,
                               const skills::SkillsOptions& s, const MissionInputs& in)
    : robot(r),
      model(m),
      skills(s),
      inputs(in),
      mapper(wm, m),
      trolleys(s.manipulation),
      selector(m, s),
      memory(s.selection.blacklist_radius),
      navigator(m, s),
      localizer(wm.localization),
      held_load(nominalHeldLoad()) {}

Pose2 MissionContext::nominalHeldLoad() const {
  return {model.gripper.offset + model.gripper.handle_to_centre, 0.0, 0.0};
}

void MissionContext::takeHeld(int id, const Pose2& pose) {
  held_trolley = id;
  const Pose2 load = state.pose.inverse().compose(pose);
  const Pose2 nominal = nominalHeldLoad();
  const Vec2 handle = load.transform({-model.gripper.handle_to_centre, 0.0});
  const bool plausible = (handle - Vec2(model.gripper.offset, 0.0)).norm() <= model.gripper.position_tolerance &&
                         std::abs(load.yaw) <= model.gripper.heading_tolerance;
  held_load = plausible ? load : nominal;
}

bool MissionContext::frontierNear(const Vec2& p, double r) const {
  for (const world_model::Frontier& f : mapper.map().frontiers)
    for (const Vec2& c : f.cells)
      if ((c - p).norm() < r) return true;
  return false;
}

int MissionContext::openFrontiers() const { return memory.openFrontiers(mapper.map().frontiers, &inputs.area); }

int MissionContext::pendingProposals() const { return memory.pendingProposals(mapper.map().proposals); }

int MissionContext::trolleysLeft() const {
  int n = 0;
  for (const skills::KnownTrolley& k : trolleys.trolleys()) n += k.state == skills::KnownTrolley::State::kSeen;
  return n;
}

bool MissionContext::explorationFinished() const {
  return openFrontiers() == 0 && pendingProposals() == 0 && trolleysLeft() == 0 && !holding();
}

skills::KnownTrolley* MissionContext::putDownHeld() {
  skills::KnownTrolley* k = trolleys.find(held_trolley);
  if (k) {
    if (!k->found_at) k->found_at = k->pose;
    k->pose = heldLoadPose();
  }
  held_trolley = -1;
  return k;
}

Pose2 MissionContext::heldLoadPose() const { return state.pose.compose(held_load); }

void MissionContext::log(const std::string& what) {
  events.push_back({now, what});
  if (sink) sink->event(now, what);
}

Polygon2 MissionContext::trolleyFootprint(const Pose2& pose, double margin) const {
  // The load's box: from the handle forward load_length, load_width wide.
  const GripperModel& g = model.gripper;
  const double back = g.handle_to_centre + margin, front = g.load_length - g.handle_to_centre + margin;
  return transformPolygon(pose,
                          rectanglePolygon({-back, -g.load_width / 2 - margin}, {front, g.load_width / 2 + margin}));
}

NodeServices::NodeServices(MissionContext& c)
    : now(c.now),
      start_time(c.start_time),
      state(c.state),
      trolleys_in_view(c.trolleys_in_view),
      motion(c.motion),
      model(c.model),
      skills(c.skills),
      inputs(c.inputs),
      mapper(c.mapper),
      trolleys(c.trolleys),
      selector(c.selector),
      memory(c.memory),
      navigator(c.navigator),
      gripper(c.robot),
      held_trolley(c.held_trolley),
      safety_ignore(c.safety_ignore),
      approach_touch(c.approach_touch),
      active_node(c.active_node),
      selection_ms(c.selection_ms),
      selection_work(c.selection_work),
      last_tour(c.last_tour),
      search(c.search),
      workers(c.workers),
      context_(c) {}

}  // namespace trolleybot::nodes
