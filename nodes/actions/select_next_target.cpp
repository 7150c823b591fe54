// SelectNextTarget: the paper's target selection (Sec. IV-A–C, TSP-PC) as a
// node. Writes {target} and {target_kind}; FAILURE when nothing reachable
// is left. What the selection found it could not reach is remembered
// (TargetMemory) and put off or given up here, with its reason.

#include <cstdio>
#include <memory>
#include <sstream>

#include "bt/builtin_nodes.h"
#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;
using skills::Target;
using skills::TargetKind;

/// The kinds in a `kinds` port value ("frontier,proposal"); throws naming a
/// kind that is none of them (the enum check rejects it at load already
/// when it is written in the XML).
void parseKinds(const std::string& text, skills::SelectionInput* in) {
  in->frontiers = in->proposals = in->trolleys_wanted = false;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
    const std::string k = a == std::string::npos ? "" : item.substr(a, b - a + 1);
    if (k == "frontier")
      in->frontiers = true;
    else if (k == "proposal")
      in->proposals = true;
    else if (k == "trolley")
      in->trolleys_wanted = true;
    else
      throw bt::RuntimeError("kinds: '" + k + "' is not frontier, proposal or trolley (in '" + text + "')");
  }
}

/// What a selection on a worker reads: its own copies, taken when it was asked for.
struct SelectionSnapshot {
  world_model::HybridMap map;
  std::vector<KnownTrolley> trolleys;
  skills::TargetMemory memory;
  Polygon2 area;
  skills::SelectionInput input;
};

class SelectNextTarget : public bt::StatefulActionNode, WithContext {
 public:
  SelectNextTarget(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : StatefulActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("nothing_left (nothing reachable is left: the frontiers left are given up)");
    p.insert(bt::OutputPort<Target>("target", "the next target (goal pose, point, id, room, group)"));
    p.insert(bt::OutputPort<std::string>("target_kind", "frontier | proposal | trolley"));
    p.insert(bt::OutputPort<Pose2>("goal", "the target's goal pose (for ComputePathToPose / NavigateToPose)"));
    p.insert(bt::EnumListInputPort("kinds", {"frontier", "proposal", "trolley"}, "frontier,proposal,trolley",
                                   "the kinds of target to consider, comma-separated"));
    p.insert(bt::InputPort<double>("recheck_wait", "10",
                                   "[s] when targets are left but none is reachable, select again every second for "
                                   "this long before they are given up (someone may stand in the way for a while)"));
    return p;
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    const auto w = bt::builtin::literalPort<double>(cfg, "recheck_wait");
    if (w && !(*w >= 0.0 && *w <= 3600.0))
      return "recheck_wait must be in [0, 3600] s, got " + cfg.ports.at("recheck_wait");
    return "";
  }
  // With workers (the mission loop) the selection runs on one, on a copy of
  // what it reads, and the node is RUNNING until it is due; without, in the tick.
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    in_ = skills::SelectionInput{};
    parseKinds(requireInput<std::string>("kinds"), &in_);
    round_ = 0;
    blocked_since_ = -1.0;
    retry_at_ = -1.0;
    // A trolley in the gripper when the tree starts over (after a hold, or a
    // mission resumed from its journal) is the target: it is taken to the dock first.
    if (c.holding() && in_.trolleys_wanted) return heldTrolley(c);
    if (!c.workers) {
      Target t = selectNow(c);
      while (!retry(c, t)) t = selectNow(c);
      return finish(c, t);
    }
    submit(c);
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    if (retry_at_ >= 0.0) {  // waiting for the robot's place to clear
      if (c.now < retry_at_) return NodeStatus::RUNNING;
      retry_at_ = -1.0;
      round_ = 0;
      submit(c);
      return NodeStatus::RUNNING;
    }
    if (!ticket_.due()) return NodeStatus::RUNNING;
    c.selection_work.push_back(ticket_.work());
    const Target t = ticket_.take();
    c.selector.commit();
    c.selection_ms.push_back(c.selector.lastStats().ms);
    c.last_tour = c.selector.lastStats().tour;
    if (!retry(c, t)) {
      submit(c);
      return NodeStatus::RUNNING;
    }
    return finish(c, t);
  }
  // The selector is the job's until it has stopped.
  void onHalted() override { ticket_.cancelAndWait(); }

 private:
  void fillInput(NodeServices& c, skills::SelectionInput* in) {
    in->robot = c.state.pose;
    in->now = c.now;
    in->trolleys_in_view = c.trolleys_in_view;
  }
  Target selectNow(NodeServices& c) {
    skills::SelectionInput in = in_;
    fillInput(c, &in);
    in.map = &c.mapper.map();
    in.trolleys = &c.trolleys.trolleys();
    in.memory = &c.memory;
    in.area = &c.inputs.area;
    const Target t = c.selector.select(in, c.navigator.freeSpace());
    c.selector.commit();
    c.selection_ms.push_back(c.selector.lastStats().ms);
    c.last_tour = c.selector.lastStats().tour;
    return t;
  }
  void submit(NodeServices& c) {
    auto snap = std::make_shared<SelectionSnapshot>();
    snap->map = c.mapper.map();
    snap->trolleys = c.trolleys.trolleys();
    snap->memory = c.memory;
    snap->area = c.inputs.area;
    snap->input = in_;
    fillInput(c, &snap->input);
    ticket_ = c.workers->submit<Target>(
        c.skills.workers.selection_per_period,
        [&selector = c.selector, space = skills::FreeSpace(c.navigator.freeSpace()), snap](WorkMeter& m) mutable {
          space.setMeter(&m);
          skills::SelectionInput in = snap->input;
          in.map = &snap->map;
          in.trolleys = &snap->trolleys;
          in.memory = &snap->memory;
          in.area = &snap->area;
          return selector.select(in, space, &m);
        });
  }
  /// After a selection found nothing: what was put off is due now, and
  /// frontiers given up after failed navigations are tried once more (the
  /// map and the robot's place have changed since), one more selection for
  /// each. False: select again.
  bool retry(NodeServices& c, const Target& t) {
    if (t.kind != TargetKind::kNone) return true;
    if (round_ == 0) {
      round_ = 1;
      if (endPutOffs(c)) return false;
    }
    if (round_ == 1) {
      round_ = 2;
      if (in_.frontiers && retryFailedFrontiers(c)) return false;
    }
    return true;
  }
  NodeStatus finish(NodeServices& c, const Target& t) {
    if (t.kind == TargetKind::kNone && waitForRoom(c)) return NodeStatus::RUNNING;
    // What the last selection could not get to.
    rememberDropped(c);
    if (t.kind == TargetKind::kNone) return nothingLeft(c, in_);
    if (c.tracing()) {
      const skills::SelectionStats& st = c.selector.lastStats();
      char buf[320];
      std::snprintf(
          buf, sizeof buf,
          "select t=%.2f robot (%.2f, %.2f) in room %d -> %s (%.2f, %.2f) goal (%.2f, %.2f) room %d group %d of "
          "T1..T4 %d/%d/%d/%d, tour cost %.1f",
          c.now, c.state.pose.x, c.state.pose.y, c.mapper.map().roomAt(c.state.pose.position()),
          skills::toString(t.kind), t.point.x(), t.point.y(), t.goal.x, t.goal.y, t.room, t.group, st.groups[1],
          st.groups[2], st.groups[3], st.groups[4], st.tour_cost);
      c.trace(buf);
    }
    clearError(*this);
    setOutput("target", t);
    setOutput("target_kind", std::string(skills::toString(t.kind)));
    setOutput("goal", t.goal);
    return NodeStatus::SUCCESS;
  }
  NodeStatus heldTrolley(NodeServices& c) {
    Target t;
    t.kind = TargetKind::kTrolley;
    t.id = c.held_trolley;
    t.point = c.heldLoadPose().position();
    t.goal = c.state.pose;
    t.room = c.mapper.map().roomAt(t.point);
    c.log("trolley " + std::to_string(t.id) + " is in the gripper: the target is the dock");
    clearError(*this);
    setOutput("target", t);
    setOutput("target_kind", std::string(skills::toString(t.kind)));
    setOutput("goal", t.goal);
    return NodeStatus::SUCCESS;
  }
  static bool endPutOffs(NodeServices& c) {
    // Only a confirmed trolley still to collect counts as waiting.
    bool any = false;
    for (const KnownTrolley& k : c.trolleys.trolleys())
      any = any || (k.state == KnownTrolley::State::kSeen && c.memory.trolleyPutOff(k.id, c.now));
    c.memory.endTrolleyPutOffs(c.now);
    return c.memory.endProposalPutOffs(c.now) || any;
  }
  static bool retryFailedFrontiers(NodeServices& c) {
    const skills::SelectionOptions& o = c.skills.selection;
    const std::vector<Vec2> back = c.memory.retryFailedFrontiers(
        [&](const Vec2& p) { return c.frontierNear(p, o.frontier_done_radius); }, o.frontier_retries);
    for (const Vec2& p : back)
      c.log("frontier at " + describe(p) + " given up earlier: tried again, nothing else is left");
    return !back.empty();
  }
  /// Targets the selection could not get to: a proposal or a trolley dropped
  /// drops_to_put_off (3) times in a row is put off (its surroundings may be
  /// mapped later), then given up when its deferrals are used up.
  static void rememberDropped(NodeServices& c) {
    const skills::SelectionStats& st = c.selector.lastStats();
    const skills::SelectionOptions& o = c.skills.selection;
    for (int id : st.dropped_proposals)
      if (c.memory.recordProposalFailure(id) >= o.drops_to_put_off) {
        c.memory.clearProposalFailures(id);
        if (putOffProposal(c, id, "proposal " + std::to_string(id), "no viewpoint the robot can reach")) continue;
        c.mapper.judgeProposal(id, world_model::ProposalState::kRejected);
        c.log("proposal " + std::to_string(id) + ": no viewpoint the robot can reach, rejected");
      }
    for (int id : st.dropped_trolleys)
      if (c.memory.recordTrolleyDrop(id) >= o.drops_to_put_off) {
        c.memory.clearTrolleyDrops(id);
        KnownTrolley* k = c.trolleys.find(id);
        if (k && putOffTrolley(c, k, "no path to its pre-grasp pose")) continue;
        c.trolleys.setState(id, KnownTrolley::State::kFailed, c.now, "no path to its pre-grasp pose");
        c.log("trolley " + std::to_string(id) + ": no path to its pre-grasp pose, given up");
      }
  }
  /// Targets are left and none was reachable: before they are given up
  /// (and the exploration ends), the map is given recheck_wait to change —
  /// someone standing in a doorway or beside the robot is mapped like a
  /// wall while there. True while it lasts: select again in a second (with
  /// workers; without, the tick selects no more).
  bool waitForRoom(NodeServices& c) {
    const skills::SelectionStats& st = c.selector.lastStats();
    if (!c.workers || (st.dropped_frontiers.empty() && st.dropped_proposals.empty() && st.dropped_trolleys.empty()))
      return false;
    const double wait = requireInput<double>("recheck_wait");
    if (blocked_since_ < 0.0) {
      blocked_since_ = c.now;
      if (wait > 0.0) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "no target left is reachable from (%.2f, %.2f): selecting again every second for up to %.0f s "
                      "before giving them up",
                      c.state.pose.x, c.state.pose.y, wait);
        c.log(buf);
      }
    }
    if (c.now - blocked_since_ >= wait) return false;
    retry_at_ = c.now + 1.0;
    return true;
  }
  /// Nothing at all is reachable: every frontier left is given up and every
  /// pending proposal rejected (the building is explored as far as the
  /// robot can go) — of the kinds this selection considered: a tree that
  /// never selects proposals leaves them pending, and ExplorationComplete
  /// says so.
  NodeStatus nothingLeft(NodeServices& c, const skills::SelectionInput& in) {
    const skills::SelectionStats& st = c.selector.lastStats();
    for (const Vec2& f : st.dropped_frontiers) c.memory.giveUpFrontier(f, false);
    std::string msg = "no target left";
    if (!st.dropped_frontiers.empty()) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "%zu frontier targets unreachable from (%.2f, %.2f) (%d without a goal pose, %d without a path, "
                    "%d given up): exploration ends",
                    st.dropped_frontiers.size(), c.state.pose.x, c.state.pose.y, st.dropped_no_goal,
                    st.dropped_unreachable, st.dropped_blacklisted);
      msg = buf;
      c.log(msg);
    }
    for (const auto& p : c.mapper.map().proposals)
      if (in.proposals &&
          (p.state == world_model::ProposalState::kNew || p.state == world_model::ProposalState::kInspected)) {
        c.mapper.judgeProposal(p.id, world_model::ProposalState::kRejected);
        c.log("proposal " + std::to_string(p.id) + ": unreachable, rejected");
      }
    setError(*this, "nothing_left", msg);
    return NodeStatus::FAILURE;
  }
  skills::SelectionInput in_;    ///< the kinds; the rest is filled per selection
  int round_ = 0;                ///< 0: first selection, 1: after ending put-offs, 2: after retrying frontiers
  double blocked_since_ = -1.0;  ///< [s] nothing reachable since then (-1: not)
  double retry_at_ = -1.0;       ///< [s] waiting to select again until then (-1: not waiting)
  Workers::Ticket<Target> ticket_;
};

}  // namespace

void registerSelectNextTarget(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<SelectNextTarget>(f, "SelectNextTarget", bt::NodeType::ACTION,
                            "TSP-PC target selection (paper Sec. IV); FAILURE when no target is left", c);
}

}  // namespace trolleybot::nodes
