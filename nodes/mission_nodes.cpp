#include "nodes/mission_nodes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/errors.h"

namespace trolleybot::nodes {

using bt::InputPort;
using bt::NodeStatus;
using bt::OutputPort;
using bt::PortsList;
using skills::KnownTrolley;
using skills::Navigator;
using skills::Target;
using skills::TargetKind;

namespace {

std::string describe(const Target& t) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s %d at (%.2f, %.2f)", skills::toString(t.kind), t.id, t.point.x(), t.point.y());
  return buf;
}

/// The shared context of a mission node; throws when there is none (a tree
/// loaded only to be checked).
class WithContext {
 public:
  explicit WithContext(MissionContext* c) : context_(c) {}
  MissionContext& ctx(const bt::TreeNode& self) const {
    if (!context_)
      throw bt::NodeExecutionError(self.fullPath(), "no mission context (the tree was loaded for checking)");
    return *context_;
  }

 private:
  MissionContext* context_;
};

Target targetInput(const bt::TreeNode& node) { return node.requireInput<Target>("target"); }

// ------------------------------------------------------------------ selection

/// Puts a target off for defer_time while it has deferrals left
/// (max_deferrals); false when none is left (the caller gives it up).
bool putOff(MissionContext& c, int* deferrals, double* retry_after, const std::string& what, const std::string& why) {
  if (*deferrals >= c.skills.mission.max_deferrals) return false;
  ++*deferrals;
  *retry_after = c.now + c.skills.mission.defer_time;
  c.log(what + " put off for " + std::to_string(c.skills.mission.defer_time) + " s: " + why);
  return true;
}

bool putOff(MissionContext& c, KnownTrolley* k, const std::string& why) {
  return putOff(c, &k->deferrals, &k->retry_after, "trolley " + std::to_string(k->id), why);
}

/// Nothing else left: frontiers given up after failed navigations that are
/// still open (a frontier cell within frontier_done_radius) come off the
/// blacklist, at most mission.frontier_retries times per place, their
/// failure counts reset. The robot stands elsewhere now and the map has
/// grown; a way that failed early may exist. True when any came back.
bool retryFailedFrontiers(MissionContext& c) {
  const skills::MissionOptions& o = c.skills.mission;
  bool any = false;
  std::vector<Vec2> still_failed;
  for (const Vec2& p : c.failed_frontiers) {
    if (c.frontierRetries(p) >= o.frontier_retries || !c.frontierNear(p, o.frontier_done_radius)) {
      still_failed.push_back(p);
      continue;
    }
    c.recordFrontierRetry(p);
    c.blacklist.erase(
        std::remove_if(c.blacklist.begin(), c.blacklist.end(), [&](const Vec2& b) { return (b - p).norm() < 1e-9; }),
        c.blacklist.end());
    c.clearFailures(p);
    char buf[128];
    std::snprintf(buf, sizeof buf, "frontier at (%.2f, %.2f) given up earlier: tried again, nothing else is left",
                  p.x(), p.y());
    c.log(buf);
    any = true;
  }
  c.failed_frontiers = std::move(still_failed);
  return any;
}

class SelectNextTarget : public bt::SyncActionNode, WithContext {
 public:
  SelectNextTarget(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : SyncActionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() {
    return {OutputPort<Target>("target", "the next target (goal pose, point, id, room, group)"),
            OutputPort<std::string>("target_kind", "frontier | proposal | trolley"),
            InputPort<std::string>("kinds", "frontier,proposal,trolley", "the kinds of target to consider")};
  }
  NodeStatus tick() override {
    MissionContext& c = ctx(*this);
    // The stuck guard: no 0.3 m of motion for stuck_time (every way out
    // failed, again and again) ends the mission with its reason instead of
    // retrying at the tick rate until the time runs out. The executive moves
    // the anchor (moved_from, moved_at) every control period; this checks it.
    if (c.moved_at > 0.0 && c.now - c.moved_at > c.skills.mission.stuck_time) {
      if (!c.stuck) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "stuck: not moved 0.3 m from (%.2f, %.2f) for %.0f s; the mission gives up",
                      c.moved_from.x(), c.moved_from.y(), c.now - c.moved_at);
        c.log(buf);
        c.stuck = true;
      }
      return NodeStatus::FAILURE;
    }
    skills::SelectionInput in;
    in.robot = c.state.pose;
    in.now = c.now;
    in.map = &c.mapper.map();
    in.trolleys = &c.trolleys.trolleys();
    in.trolleys_in_view = c.trolleys_in_view;
    in.blacklist = c.blacklist;
    in.proposal_blacklist = c.proposal_blacklist;
    in.area = &c.inputs.area;
    for (const auto& [id, off] : c.proposals_put_off)
      if (off.retry_after > c.now) in.proposals_put_off.push_back(id);
    const std::string kinds = requireInput<std::string>("kinds");
    in.frontiers = kinds.find("frontier") != std::string::npos;
    in.proposals = kinds.find("proposal") != std::string::npos;
    in.trolleys_wanted = kinds.find("trolley") != std::string::npos;
    Target t = c.selector.select(in, c.navigator);
    if (t.kind == TargetKind::kNone) {
      // Nothing else left: the trolleys and proposals put off are due now.
      bool deferred = false;
      for (const KnownTrolley& k : c.trolleys.trolleys())
        if (k.state == KnownTrolley::State::kSeen && k.retry_after > c.now) {
          c.trolleys.find(k.id)->retry_after = c.now;
          deferred = true;
        }
      for (auto& [id, off] : c.proposals_put_off)
        if (off.retry_after > c.now) {
          off.retry_after = c.now;
          deferred = true;
        }
      in.proposals_put_off.clear();
      if (deferred) t = c.selector.select(in, c.navigator);
    }
    if (t.kind == TargetKind::kNone && in.frontiers && retryFailedFrontiers(c)) {
      in.blacklist = c.blacklist;
      t = c.selector.select(in, c.navigator);
    }
    const skills::SelectionStats& st = c.selector.lastStats();
    c.selection_ms.push_back(st.ms);
    // Targets the robot cannot get to: a proposal dropped three times in a
    // row is put off (its surroundings may be mapped later: held-out office
    // seed 7 dropped proposal 2 at 173 s, its side of the room unmapped, and
    // inspected it at 265 s), then rejected when its deferrals are used up;
    // when nothing at all is reachable, every frontier left is given up too
    // (the building is explored as far as the robot can go).
    for (int id : st.dropped_proposals)
      if (++c.proposal_failures[id] >= 3) {
        c.proposal_failures[id] = 0;
        MissionContext::PutOff& off = c.proposals_put_off[id];
        if (putOff(c, &off.deferrals, &off.retry_after, "proposal " + std::to_string(id),
                   "no viewpoint the robot can reach"))
          continue;
        c.mapper.judgeProposal(id, world_model::ProposalState::kRejected);
        c.log("proposal " + std::to_string(id) + ": no viewpoint the robot can reach, rejected");
      }
    // A trolley dropped three times in a row is put off like a failed
    // approach (the map may show a way to its handle later), then given up
    // (office seed 2 gave one up 90 s after it was first seen, its room
    // half mapped).
    for (int id : st.dropped_trolleys)
      if (++c.trolley_failures[id] >= 3) {
        c.trolley_failures[id] = 0;
        KnownTrolley* k = c.trolleys.find(id);
        if (k && putOff(c, k, "no path to its pre-grasp pose")) continue;
        c.trolleys.setState(id, KnownTrolley::State::kFailed, c.now, "no path to its pre-grasp pose");
        c.log("trolley " + std::to_string(id) + ": no path to its pre-grasp pose, given up");
      }
    if (t.kind == TargetKind::kNone) {
      for (const Vec2& f : st.dropped_frontiers) c.blacklist.push_back(f);
      if (!st.dropped_frontiers.empty()) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "%zu frontier targets unreachable from (%.2f, %.2f) (%d without a goal pose, %d without a path, "
                      "%d blacklisted): exploration ends",
                      st.dropped_frontiers.size(), c.state.pose.x, c.state.pose.y, st.dropped_no_goal,
                      st.dropped_unreachable, st.dropped_blacklisted);
        c.log(buf);
      }
      for (const auto& p : c.mapper.map().proposals)
        if (p.state == world_model::ProposalState::kNew || p.state == world_model::ProposalState::kInspected) {
          c.mapper.judgeProposal(p.id, world_model::ProposalState::kRejected);
          c.log("proposal " + std::to_string(p.id) + ": unreachable, rejected");
        }
      return NodeStatus::FAILURE;
    }
    static const bool trace = std::getenv("TROLLEYBOT_TRACE") != nullptr;  // debugging output only
    if (trace)
      std::printf(
          "    select t=%.2f robot (%.2f, %.2f) -> %s (%.2f, %.2f) goal (%.2f, %.2f) room %d group %d of "
          "T1..T4 %d/%d/%d/%d, tour cost %.1f\n",
          c.now, c.state.pose.x, c.state.pose.y, skills::toString(t.kind), t.point.x(), t.point.y(), t.goal.x, t.goal.y,
          t.room, t.group, st.groups[1], st.groups[2], st.groups[3], st.groups[4], st.tour_cost);
    setOutput("target", t);
    setOutput("target_kind", std::string(skills::toString(t.kind)));
    return NodeStatus::SUCCESS;
  }
};

class IsTargetKind : public bt::ConditionNode {
 public:
  using ConditionNode::ConditionNode;
  static PortsList providedPorts() {
    return {InputPort<std::string>("target_kind", "{target_kind}", "the kind SelectNextTarget gave"),
            InputPort<std::string>("kind", "frontier | proposal | trolley")};
  }
  NodeStatus tick() override {
    const std::string want = requireInput<std::string>("kind");
    TargetKind k;
    if (!skills::parseTargetKind(want, &k))
      throw bt::NodeExecutionError(fullPath(), "kind '" + want + "' is not frontier, proposal or trolley");
    return requireInput<std::string>("target_kind") == want ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

class TrolleyInView : public bt::ConditionNode, WithContext {
 public:
  TrolleyInView(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : ConditionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() { return {}; }
  NodeStatus tick() override {
    const MissionContext& c = ctx(*this);
    return !c.holding() && !c.trolleys_in_view.empty() ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

class ExplorationComplete : public bt::ConditionNode, WithContext {
 public:
  ExplorationComplete(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : ConditionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() { return {}; }
  NodeStatus tick() override {
    const MissionContext& c = ctx(*this);
    int seen = 0;
    for (const KnownTrolley& k : c.trolleys.trolleys()) seen += k.state == KnownTrolley::State::kSeen;
    return !c.stuck && c.openFrontiers() == 0 && c.pendingProposals() == 0 && seen == 0 && !c.holding()
               ? NodeStatus::SUCCESS
               : NodeStatus::FAILURE;
  }
};

class TrolleyConfirmed : public bt::ConditionNode, WithContext {
 public:
  TrolleyConfirmed(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : ConditionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() { return {InputPort<Target>("target", "{target}", "a proposal or trolley target")}; }
  NodeStatus tick() override {
    const MissionContext& c = ctx(*this);
    const Target t = targetInput(*this);
    if (t.kind == TargetKind::kTrolley) return NodeStatus::SUCCESS;
    for (const auto& p : c.mapper.map().proposals)
      if (p.id == t.id)
        return p.state == world_model::ProposalState::kTrolley ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
    return NodeStatus::FAILURE;
  }
};

// ------------------------------------------------------------------ motion

/// Base of the nodes that drive: halting stops the navigator (and so the robot).
class Driving : public bt::StatefulActionNode, protected WithContext {
 public:
  Driving(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : StatefulActionNode(name, config), WithContext(c) {}
  void onHalted() override {
    if (started_) ctx(*this).navigator.cancel();
    started_ = false;
  }

 protected:
  /// Starts a planned drive; false (reason in `why_`) when no path.
  bool drive(const Pose2& goal, bool holding, std::vector<Polygon2> passable = {}, bool any_heading = false,
             bool tight_goal = false) {
    MissionContext& c = ctx(*this);
    skills::NavigationGoal g;
    g.pose = goal;
    g.holding = holding;
    g.passable = std::move(passable);
    g.any_heading = any_heading;
    g.tight_goal = tight_goal;
    started_ = true;
    c.active_node = fullPath();
    if (!c.navigator.start(c.mapper.map(), c.state.pose, g, c.now)) {
      why_ = c.navigator.reason();
      return false;
    }
    return true;
  }
  void straight(double distance, bool holding) {
    MissionContext& c = ctx(*this);
    started_ = true;
    c.active_node = fullPath();
    c.navigator.startStraight(c.state.pose, distance, holding);
  }
  Navigator::Status navStatus() { return ctx(*this).navigator.status(); }
  bool started_ = false;
  std::string why_;
};

class NavigateTo : public Driving {
 public:
  using Driving::Driving;
  static PortsList providedPorts() { return {InputPort<Target>("target", "{target}", "where to go")}; }
  NodeStatus onStart() override {
    target_ = targetInput(*this);
    regoaled_ = false;
    viewpoint_ = false;
    if (explored()) {
      countVisit();
      return NodeStatus::SUCCESS;
    }
    // A frontier is a place to look from: the 360° LiDAR does not care
    // which way the robot faces there.
    if (!drive(target_.goal, ctx(*this).holding(), {}, target_.kind == TargetKind::kFrontier)) {
      if (lookFromViewpoint(why_)) return NodeStatus::RUNNING;
      return fail(why_);
    }
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    MissionContext& c = ctx(*this);
    if (explored()) {
      c.navigator.cancel();
      started_ = false;
      countVisit();
      return NodeStatus::SUCCESS;
    }
    switch (navStatus()) {
      case Navigator::Status::kReached:
        started_ = false;
        // Reached but still a frontier: nothing more to see from here.
        if (target_.kind == TargetKind::kFrontier &&
            c.frontierNear(target_.point, c.skills.mission.frontier_done_radius)) {
          c.blacklist.push_back(target_.point);
          if (viewpoint_) {
            // Looked at, not reached: the frontier may still be driven to
            // once the rest is explored.
            c.failed_frontiers.push_back(target_.point);
            c.log(describe(target_) + " looked at from a viewpoint and still open: put off until nothing else is left");
          } else {
            c.log(describe(target_) + " reached and still open: not selected again");
          }
        } else {
          countVisit();
        }
        return NodeStatus::SUCCESS;
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      default:
        // The goal pose itself became blocked (the map filled in around
        // it): once, a new one near the same target point.
        if (c.navigator.lastPlanStatus() == skills::PlanResult::Status::kGoalBlocked && !regoaled_ &&
            target_.kind == TargetKind::kFrontier) {
          regoaled_ = true;
          if (const auto g = c.navigator.freePoseNear(c.mapper.map(), target_.point, 0.6,
                                                      c.skills.mission.goal_search_radius, c.holding()))
            if (drive(*g, c.holding(), {}, true)) return NodeStatus::RUNNING;
        }
        if (lookFromViewpoint(c.navigator.reason())) return NodeStatus::RUNNING;
        return fail(why_);
    }
  }

 private:
  bool regoaled_ = false;
  bool viewpoint_ = false;  ///< driving to a viewpoint of the frontier, not to its goal pose
  /// A frontier target done (reached, or no longer a frontier): the
  /// max_frontier_visits-th time at one place, that place is not selected
  /// again — a frontier that comes back there each time (the face of a
  /// counter seen, then lost) would otherwise hold the robot for good,
  /// first in its tour whenever it lies in the robot's own room.
  void countVisit() {
    MissionContext& c = ctx(*this);
    const int most = c.skills.mission.max_frontier_visits;
    if (target_.kind != TargetKind::kFrontier || most <= 0 || c.recordFrontierVisit(target_.point) < most) return;
    c.blacklist.push_back(target_.point);
    c.log(describe(target_) + " done " + std::to_string(most) + " times and back again: not selected again");
  }
  /// Once per frontier target, after its goal pose failed (no path, the
  /// path blocked, the search budget spent): a drive to a pose in open
  /// space that sees it (Navigator::viewpointNear). A room seen only
  /// through its door has its frontier goal poses in the little of it that
  /// is known, which the car-like base may not be able to turn into; from
  /// the door the LiDAR maps the room and the next goals lie in open space.
  bool lookFromViewpoint(const std::string& why) {
    MissionContext& c = ctx(*this);
    const double range = c.skills.mission.viewpoint_range;
    const std::string first = why;
    why_ = why;  // the reason when there is no viewpoint
    if (target_.kind != TargetKind::kFrontier || viewpoint_ || range <= 0.0 || c.navigator.lastPlanTrapped())
      return false;
    viewpoint_ = true;
    const std::optional<Pose2> v = c.navigator.viewpointNear(c.mapper.map(), target_.point, c.state.pose.position(),
                                                             std::min(1.0, range), range, c.holding());
    if (!v || (v->position() - target_.goal.position()).norm() < 0.3) return false;
    if (!drive(*v, c.holding(), {}, true)) {
      why_ = first + "; its viewpoint: " + why_;
      return false;
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "; looking at it from (%.2f, %.2f)", v->x, v->y);
    c.log("navigation to " + describe(target_) + " failed: " + first + buf);
    return true;
  }
  bool explored() const {
    const MissionContext& c = ctx(*this);
    return target_.kind == TargetKind::kFrontier &&
           !c.frontierNear(target_.point, c.skills.mission.frontier_done_radius);
  }
  NodeStatus fail(const std::string& why) {
    MissionContext& c = ctx(*this);
    started_ = false;
    // A target is given up after its second failure (the next selection
    // finds it a new goal pose); a robot that cannot leave where it stands
    // is no fault of the target.
    if (!c.navigator.lastPlanTrapped() && c.recordFailure(target_.point) >= 2) {
      (target_.kind == TargetKind::kProposal ? c.proposal_blacklist : c.blacklist).push_back(target_.point);
      if (target_.kind == TargetKind::kFrontier) c.failed_frontiers.push_back(target_.point);
      c.log("navigation to " + describe(target_) + " failed again, not selected again: " + why);
    } else {
      c.log("navigation to " + describe(target_) + " failed: " + why);
    }
    return NodeStatus::FAILURE;
  }
  Target target_;
};

class InspectProposal : public Driving {
 public:
  using Driving::Driving;
  static PortsList providedPorts() { return {InputPort<Target>("target", "{target}", "a proposal target")}; }
  NodeStatus onStart() override {
    target_ = targetInput(*this);
    if (target_.kind != TargetKind::kProposal)
      throw bt::NodeExecutionError(fullPath(),
                                   "target is a " + std::string(skills::toString(target_.kind)) + ", not a proposal");
    looking_ = false;
    if (confirmed()) return NodeStatus::SUCCESS;
    if (!drive(target_.goal, false)) return failed(why_);
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    MissionContext& c = ctx(*this);
    if (confirmed()) {
      c.navigator.cancel();
      started_ = false;
      return NodeStatus::SUCCESS;
    }
    if (!looking_) {
      switch (navStatus()) {
        case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
        case Navigator::Status::kReached:
          looking_ = true;
          look_until_ = c.now + c.skills.mission.inspect_dwell;
          return NodeStatus::RUNNING;
        default: return failed(c.navigator.reason());
      }
    }
    if (c.now < look_until_) return NodeStatus::RUNNING;
    // The camera saw no trolley from here: a first look leaves the proposal
    // inspected, a second (from another viewpoint) rejects it.
    started_ = false;
    const world_model::ProposalState now_state = state() == world_model::ProposalState::kNew
                                                     ? world_model::ProposalState::kInspected
                                                     : world_model::ProposalState::kRejected;
    c.mapper.judgeProposal(target_.id, now_state);
    c.log(describe(target_) + ": no trolley seen, " + world_model::toString(now_state));
    return NodeStatus::SUCCESS;
  }

 private:
  world_model::ProposalState state() const {
    for (const auto& p : ctx(*this).mapper.map().proposals)
      if (p.id == target_.id) return p.state;
    return world_model::ProposalState::kRejected;
  }
  bool confirmed() const { return state() == world_model::ProposalState::kTrolley; }
  NodeStatus failed(const std::string& why) {
    MissionContext& c = ctx(*this);
    started_ = false;
    if (++c.proposal_failures[target_.id] >= 2) {
      c.mapper.judgeProposal(target_.id, world_model::ProposalState::kRejected);
      c.log(describe(target_) + " unreachable, rejected: " + why);
    } else {
      c.log(describe(target_) + ": viewpoint not reached: " + why);
    }
    return NodeStatus::FAILURE;
  }
  Target target_;
  bool looking_ = false;
  double look_until_ = 0.0;
};

class ApproachTrolley : public Driving {
 public:
  using Driving::Driving;
  static PortsList providedPorts() { return {InputPort<Target>("target", "{target}", "a trolley target")}; }
  NodeStatus onStart() override {
    MissionContext& c = ctx(*this);
    target_ = targetInput(*this);
    const KnownTrolley* k = trolley();
    if (!k) return fail("the target is no known trolley");
    final_ = false;
    looking_ = false;
    looked_ = false;
    const Pose2 pre = c.selector.preGraspPose(k->pose);
    // Near and lined up already (a retry): straight to the handle.
    if (lined_up(pre)) return startFinal();
    return startCoarse();
  }
  NodeStatus onRunning() override {
    MissionContext& c = ctx(*this);
    switch (navStatus()) {
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached:
        if (looking_) {  // seen the space behind the trolley: now to the pre-grasp pose
          looking_ = false;
          return startCoarse();
        }
        if (!final_) return startFinal();
        started_ = false;
        c.safety_ignore.clear();
        return NodeStatus::SUCCESS;
      default: {
        c.safety_ignore.clear();
        return fail(c.navigator.reason());
      }
    }
  }
  void onHalted() override {
    ctx(*this).safety_ignore.clear();
    Driving::onHalted();
  }

 private:
  KnownTrolley* trolley() { return ctx(*this).trolleys.find(target_.id); }
  /// To the pre-grasp pose — nearer the handle when a wall or furniture is
  /// in the way behind the trolley; when the space there is not known yet
  /// (the trolley hides it), first to a free pose that looks at it.
  NodeStatus startCoarse() {
    MissionContext& c = ctx(*this);
    const KnownTrolley* k = trolley();
    if (!k) return fail("the target is no known trolley");
    const Pose2 grasp = c.selector.graspPose(k->pose);
    std::string why = "no room behind the trolley for the pre-grasp pose";
    // Farther first, on the handle's line first; then up to 8 cm beside it
    // (the final approach steers back onto the line, the gripper takes
    // 15 cm); then with half the margin.
    const double margin = c.skills.planning.clearance_margin;
    for (double need : {margin, 0.5 * margin})
      for (double f : {1.0, 0.7, 0.4})
        for (double side : {0.0, 0.08, -0.08}) {
          const double d = f * c.skills.mission.pre_grasp_distance;
          const double cy = std::cos(grasp.yaw), sy = std::sin(grasp.yaw);
          const Pose2 p{grasp.x - d * cy - side * sy, grasp.y - d * sy + side * cy, grasp.yaw};
          if (c.navigator.clearance(c.mapper.map(), p, false) < need) continue;
          if (drive(p, false, {}, false, need < margin)) return NodeStatus::RUNNING;
          why = why_;
        }
    if (!looked_) {
      looked_ = true;
      const Pose2 pre = c.selector.preGraspPose(k->pose);
      if (const std::optional<Pose2> look = c.navigator.freePoseNear(c.mapper.map(), pre.position(), 0.8, 3.0, false)) {
        if (drive(*look, false)) {
          looking_ = true;
          c.log("approach to " + describe(target_) + ": looking at the space behind it first");
          return NodeStatus::RUNNING;
        }
      }
    }
    return fail(why);
  }
  bool lined_up(const Pose2& pre) {
    const MissionContext& c = ctx(*this);
    const Pose2& r = c.state.pose;
    const Vec2 along(std::cos(pre.yaw), std::sin(pre.yaw));
    const Vec2 d = r.position() - pre.position();
    const double lateral = std::abs(along.x() * d.y() - along.y() * d.x());
    const double ahead = along.dot(d);
    return lateral < 0.1 && std::abs(wrapAngle(r.yaw - pre.yaw)) < 0.1 && ahead > -0.3 &&
           ahead < c.skills.mission.pre_grasp_distance;
  }
  NodeStatus startFinal() {
    MissionContext& c = ctx(*this);
    KnownTrolley* k = trolley();
    if (!k) return fail("the trolley is no longer known");
    final_ = true;
    // From the newest estimate: straight along the trolley's heading to the
    // grasp pose (the trolley's own returns do not stop the robot now).
    const Pose2 grasp = c.selector.graspPose(k->pose);
    const Vec2 along(std::cos(grasp.yaw), std::sin(grasp.yaw));
    const double distance = along.dot(grasp.position() - c.state.pose.position());
    if (distance <= 0.02) {
      started_ = false;
      return NodeStatus::SUCCESS;
    }
    c.safety_ignore = {c.trolleyFootprint(k->pose, 0.15)};
    char buf[200];
    std::snprintf(buf, sizeof buf, "final approach to trolley %d at (%.2f, %.2f, %.2f): %.2f m from (%.2f, %.2f, %.2f)",
                  k->id, k->pose.x, k->pose.y, k->pose.yaw, distance, c.state.pose.x, c.state.pose.y, c.state.pose.yaw);
    c.log(buf);
    started_ = true;
    c.active_node = fullPath();
    c.navigator.startApproach(c.state.pose, grasp);
    return NodeStatus::RUNNING;
  }
  NodeStatus fail(const std::string& why) {
    MissionContext& c = ctx(*this);
    started_ = false;
    if (KnownTrolley* k = trolley()) k->reason = "approach failed: " + why;
    c.log("approach to " + describe(target_) + " failed: " + why);
    return NodeStatus::FAILURE;
  }
  Target target_;
  bool final_ = false;
  bool looking_ = false, looked_ = false;
};

class ReturnToDock : public Driving {
 public:
  using Driving::Driving;
  static PortsList providedPorts() { return {}; }
  NodeStatus onStart() override {
    MissionContext& c = ctx(*this);
    if (!c.holding()) return NodeStatus::SUCCESS;
    // The base pose that puts the load's centre on the dock, for headings
    // from the dock's own around the circle; the first that has a path.
    const GripperModel& g = c.model.gripper;
    const double reach = g.offset + g.handle_to_centre;
    std::string last;
    bool last_blocked = true;
    for (int k = 0; k < 8; ++k) {
      const int j = (k % 2 == 0) ? k / 2 : -(k + 1) / 2;
      const double yaw = wrapAngle(c.inputs.dock.yaw + j * M_PI / 4);
      const Pose2 goal{c.inputs.dock.x - reach * std::cos(yaw), c.inputs.dock.y - reach * std::sin(yaw), yaw};
      if (drive(goal, true)) return NodeStatus::RUNNING;
      // The reason to report: a search that failed says more than a dock
      // heading whose pose is blocked.
      if (last_blocked) {
        last = why_;
        last_blocked = c.navigator.lastPlanStatus() == skills::PlanResult::Status::kGoalBlocked;
      }
    }
    return fail("no path to the dock holding the trolley: " + last);
  }
  NodeStatus onRunning() override {
    MissionContext& c = ctx(*this);
    switch (navStatus()) {
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default: return fail(c.navigator.reason());
    }
  }

 private:
  NodeStatus fail(const std::string& why) {
    MissionContext& c = ctx(*this);
    started_ = false;
    if (KnownTrolley* k = c.trolleys.find(c.held_trolley)) k->reason = why;
    c.log("return to the dock failed: " + why);
    return NodeStatus::FAILURE;
  }
};

class BackUp : public Driving {
 public:
  using Driving::Driving;
  static PortsList providedPorts() { return {InputPort<double>("distance", "1.0", "[m] how far to reverse")}; }
  NodeStatus onStart() override {
    MissionContext& c = ctx(*this);
    const double d = requireInput<double>("distance");
    if (!(d > 0.0)) return NodeStatus::SUCCESS;
    // Only as far as the footprint stays clear behind.
    const Pose2& r = c.state.pose;
    double ok = 0.0;
    for (double s = 0.1; s <= d + 1e-9; s += 0.1) {
      const Pose2 p{r.x - s * std::cos(r.yaw), r.y - s * std::sin(r.yaw), r.yaw};
      if (c.navigator.bodyClearance(c.mapper.map(), p, c.holding()) < 0.05) break;
      ok = s;
    }
    if (ok < 0.1) {
      c.log("back-up: no room behind the robot");
      return NodeStatus::FAILURE;
    }
    straight(-ok, c.holding());
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    switch (navStatus()) {
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default: started_ = false; return NodeStatus::FAILURE;
    }
  }
};

// ------------------------------------------------------------------ gripper

class Grasp : public bt::SyncActionNode, WithContext {
 public:
  Grasp(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : SyncActionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() { return {InputPort<Target>("target", "{target}", "the trolley to take")}; }
  NodeStatus tick() override {
    MissionContext& c = ctx(*this);
    const Target t = targetInput(*this);
    KnownTrolley* k = c.trolleys.find(t.id);
    if (!k) return NodeStatus::FAILURE;
    ++k->grasp_attempts;
    const hw::GraspResult r = c.robot.grasp();
    if (!r.success) {
      k->reason = "grasp failed: " + r.reason;
      c.log("grasp of " + describe(t) + " failed: " + r.reason);
      return NodeStatus::FAILURE;
    }
    c.held_trolley = k->id;
    c.trolleys.setState(k->id, KnownTrolley::State::kHeld);
    // Where it stood is free now: it moves with the robot.
    c.mapper.clearArea(c.trolleyFootprint(k->pose, 0.2));
    if (k->proposal >= 0) c.mapper.removeProposal(k->proposal);
    for (const auto& p : c.mapper.map().proposals)
      if ((p.centroid - k->pose.position()).norm() < c.skills.mission.proposal_match_distance) {
        c.mapper.removeProposal(p.id);
        break;
      }
    c.log("grasped " + describe(t));
    return NodeStatus::SUCCESS;
  }
};

/// A trolley put down away from where it was grasped is known there from
/// then on: the camera's next look at it is the same trolley (given up or
/// released), not a new one to approach (terminal seed 1, fast profile,
/// stop 21: a trolley with no path to the dock was given up, put down 1.4 m
/// on, seen again as new, grasped, given up... four times, until the robot
/// had boxed itself in with it).
void putDownHeld(MissionContext& c) {
  if (KnownTrolley* k = c.trolleys.find(c.held_trolley)) {
    const Vec2 centre = c.state.pose.transform({c.model.gripper.offset + c.model.gripper.handle_to_centre, 0.0});
    if (!k->found_at) k->found_at = k->pose;
    k->pose = {centre.x(), centre.y(), c.state.pose.yaw};
  }
  c.held_trolley = -1;
}

class Release : public bt::SyncActionNode, WithContext {
 public:
  Release(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : SyncActionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() { return {}; }
  NodeStatus tick() override {
    MissionContext& c = ctx(*this);
    if (!c.holding()) return NodeStatus::FAILURE;
    if (!c.robot.release()) return NodeStatus::FAILURE;
    const bool at_dock = (c.state.pose.transform({c.model.gripper.offset + c.model.gripper.handle_to_centre, 0.0}) -
                          c.inputs.dock.position())
                             .norm() <= c.inputs.dock_radius;
    c.trolleys.setState(c.held_trolley, at_dock ? KnownTrolley::State::kCollected : KnownTrolley::State::kFailed, c.now,
                        at_dock ? "" : "released away from the dock");
    c.log(std::string("released trolley ") + std::to_string(c.held_trolley) +
          (at_dock ? " at the dock" : " away from the dock"));
    putDownHeld(c);
    return at_dock ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

class MarkTrolleyFailed : public bt::SyncActionNode, WithContext {
 public:
  MarkTrolleyFailed(const std::string& name, const bt::NodeConfig& config, MissionContext* c)
      : SyncActionNode(name, config), WithContext(c) {}
  static PortsList providedPorts() { return {InputPort<Target>("target", "{target}", "the trolley given up")}; }
  NodeStatus tick() override {
    MissionContext& c = ctx(*this);
    const Target t = targetInput(*this);
    const int id = c.holding() ? c.held_trolley : t.id;
    if (c.holding()) {
      c.robot.release();
      putDownHeld(c);
    }
    KnownTrolley* k = c.trolleys.find(id);
    if (k) {
      // An approach that failed (no room behind the trolley yet, no path to
      // its pre-grasp pose, the path blocked on the way) puts the trolley
      // off: exploring on may show a way to its handle. After
      // max_deferrals, or when the grasp itself failed, it is given up.
      if (k->reason.rfind("approach failed", 0) == 0 && putOff(c, k, k->reason)) return NodeStatus::SUCCESS;
      c.trolleys.setState(id, KnownTrolley::State::kFailed, c.now, k->reason.empty() ? "given up" : k->reason);
      c.log("gave up on trolley " + std::to_string(id) + ": " + k->reason);
    }
    return NodeStatus::SUCCESS;
  }
};

template <typename T>
void add(bt::BehaviorTreeFactory& f, const std::string& id, bt::NodeType type, const std::string& doc,
         MissionContext* c) {
  bt::NodeManifest m;
  m.id = id;
  m.type = type;
  m.ports = T::providedPorts();
  m.description = doc;
  f.registerBuilder(
      m, [c](const std::string& name, const bt::NodeConfig& config) { return std::make_unique<T>(name, config, c); });
}

}  // namespace

void registerMissionNodes(bt::BehaviorTreeFactory& f, MissionContext* c) {
  bt::registerConverter<Target>(
      "trolleybot::skills::Target",
      [](const std::string& s) -> Target {
        throw bt::RuntimeError("a target cannot be written in XML ('" + s + "'); it comes from SelectNextTarget");
      },
      [](const Target& t) { return describe(t); });
  using bt::NodeType;
  add<SelectNextTarget>(f, "SelectNextTarget", NodeType::ACTION,
                        "TSP-PC target selection (paper Sec. IV); FAILURE when no target is left", c);
  bt::NodeManifest kind;
  kind.id = "IsTargetKind";
  kind.type = NodeType::CONDITION;
  kind.ports = IsTargetKind::providedPorts();
  kind.description = "SUCCESS when target_kind is kind";
  f.registerBuilder(kind, [](const std::string& name, const bt::NodeConfig& config) {
    return std::make_unique<IsTargetKind>(name, config);
  });
  add<TrolleyInView>(f, "TrolleyInView", NodeType::CONDITION,
                     "the camera sees a confirmed trolley not yet collected (and the gripper is empty)", c);
  add<ExplorationComplete>(f, "ExplorationComplete", NodeType::CONDITION,
                           "no open frontier, pending proposal or confirmed trolley is left", c);
  add<TrolleyConfirmed>(f, "TrolleyConfirmed", NodeType::CONDITION, "the target is a confirmed trolley", c);
  add<NavigateTo>(f, "NavigateTo", NodeType::ACTION,
                  "plan (Hybrid A*) and follow (NMPC) to the target's goal; a frontier is done when explored", c);
  add<InspectProposal>(f, "InspectProposal", NodeType::ACTION,
                       "drive to the proposal's viewpoint and look; two looks without a trolley reject it", c);
  add<ApproachTrolley>(f, "ApproachTrolley", NodeType::ACTION,
                       "coarse-to-fine: the pre-grasp pose, then straight to the handle", c);
  add<Grasp>(f, "Grasp", NodeType::ACTION, "take the trolley's handle", c);
  add<ReturnToDock>(f, "ReturnToDock", NodeType::ACTION, "carry the held trolley to the dock", c);
  add<Release>(f, "Release", NodeType::ACTION, "let go of the trolley (SUCCESS when at the dock)", c);
  add<BackUp>(f, "BackUp", NodeType::ACTION, "reverse in a straight line, as far as there is room", c);
  add<MarkTrolleyFailed>(f, "MarkTrolleyFailed", NodeType::ACTION,
                         "give up on the trolley (dropping it if held), with its reason", c);
}

}  // namespace trolleybot::nodes
