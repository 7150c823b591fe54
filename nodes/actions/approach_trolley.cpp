// ApproachTrolley: coarse to fine (paper Sec. IV-E). A planned drive to the
// pre-grasp pose behind the handle — nearer the handle when something is in
// the way behind the trolley, and first to a pose that looks at the space
// behind it when that is not known yet — then the straight final approach
// along the trolley's heading, the trolley's own returns ignored by the
// safety check meanwhile.

#include <cmath>
#include <cstdio>

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;
using skills::Navigator;
using skills::Target;

class ApproachTrolley : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts(
        "unknown_trolley | trolley_gone | no_room_behind | no_path | goal_blocked | start_blocked | safety_stop | "
        "following_failed");
    p.insert(bt::InputPort<Target>("target", "{target}", "a trolley target"));
    return p;
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    target_ = targetInput(*this);
    clearError(*this);
    const KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the target is no known trolley");
    if (k->state == KnownTrolley::State::kGone) return gone();
    final_ = false;
    looking_ = false;
    looked_ = false;
    coarse_ = false;
    const Pose2 pre = c.selector.preGraspPose(k->pose);
    // Near and lined up already (a retry): straight to the handle.
    if (lined_up(pre)) return startFinal();
    return startCoarse();
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
    if (const KnownTrolley* k = trolley(); k && k->state == KnownTrolley::State::kGone) {
      c.navigator.cancel();
      c.safety_ignore.clear();
      return gone();
    }
    if (final_ && c.approach_touch) return touched();
    switch (navStatus()) {
      case Navigator::Status::kPlanning: return NodeStatus::RUNNING;
      case Navigator::Status::kFollowing:
        if (coarse_ && !announced_) announce();
        return NodeStatus::RUNNING;
      case Navigator::Status::kReached:
        if (coarse_ && !announced_) announce();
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
        if (coarse_ && c.navigator.failedPlanning()) return coarseFailed();
        return fail(navigationErrorCode(), c.navigator.reason());
      }
    }
  }
  void onHalted() override {
    ctx(*this).safety_ignore.clear();
    ctx(*this).approach_touch = false;
    Driving::onHalted();
  }

 private:
  KnownTrolley* trolley() { return ctx(*this).trolleys.find(target_.id); }
  /// To the pre-grasp pose — nearer the handle when a wall or furniture is
  /// in the way behind the trolley; when the space there is not known yet
  /// (the trolley hides it), first to a free pose that looks at it.
  NodeStatus startCoarse() {
    NodeServices& c = ctx(*this);
    const KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the target is no known trolley");
    const Pose2 grasp = c.selector.graspPose(k->pose);
    // Farther first, on the handle's line first; then up to 8 cm beside it
    // (the final approach steers back onto the line, the gripper takes
    // 15 cm); then with half the margin. Each is tried only where the
    // footprint keeps that margin; then, once, a pose that looks at the
    // space behind the trolley. One request, off the control period.
    const double margin = c.skills.planning.clearance_margin;
    std::vector<skills::GoalCandidate> goals;
    for (double need : {margin, 0.5 * margin})
      for (double f : {1.0, 0.7, 0.4})
        for (double side : {0.0, 0.08, -0.08}) {
          const double d = f * c.skills.manipulation.pre_grasp_distance;
          const double cy = std::cos(grasp.yaw), sy = std::sin(grasp.yaw);
          goals.push_back(poseCandidate({grasp.x - d * cy - side * sy, grasp.y - d * sy + side * cy, grasp.yaw}, false,
                                        false, need < margin));
          goals.back().min_clearance = need;
        }
    look_index_ = -1;
    if (!looked_) {
      looked_ = true;
      skills::GoalCandidate look;
      look.kind = skills::GoalCandidate::Kind::kFreePoseNear;
      look.point = c.selector.preGraspPose(k->pose).position();
      look.r_min = 0.8;
      look.r_max = 3.0;
      look_index_ = static_cast<int>(goals.size());
      goals.push_back(look);
    }
    coarse_ = true;
    announced_ = false;
    if (drive(goals)) return NodeStatus::RUNNING;
    return coarseFailed();
  }
  /// The coarse request is followed: to the space behind first, when it is the look.
  void announce() {
    announced_ = true;
    if (look_index_ < 0 || ctx(*this).navigator.chosenCandidate() != look_index_) return;
    looking_ = true;
    ctx(*this).log("approach to " + describe(target_) + ": looking at the space behind it first");
  }
  /// No pre-grasp pose had a path (or room), nor the look behind.
  NodeStatus coarseFailed() {
    planFailed();
    // The last pre-grasp pose searched says why (the look is a last resort).
    const std::vector<skills::PlanAttempt>& tries = ctx(*this).navigator.attempts();
    const skills::PlanAttempt* last = nullptr;
    for (size_t i = 0; i < tries.size(); ++i)
      if (!tries[i].skipped && static_cast<int>(i) != look_index_) last = &tries[i];
    if (!last) return fail("no_room_behind", "no room behind the trolley for the pre-grasp pose");
    return fail(planErrorCode(*last), std::string("no path (") + skills::toString(last->status) + "): " + last->reason);
  }
  bool lined_up(const Pose2& pre) {
    const NodeServices& c = ctx(*this);
    const Pose2& r = c.state.pose;
    const Vec2 along(std::cos(pre.yaw), std::sin(pre.yaw));
    const Vec2 d = r.position() - pre.position();
    const double lateral = std::abs(along.x() * d.y() - along.y() * d.x());
    const double ahead = along.dot(d);
    return lateral < 0.1 && std::abs(wrapAngle(r.yaw - pre.yaw)) < 0.1 && ahead > -0.3 &&
           ahead < c.skills.manipulation.pre_grasp_distance;
  }
  NodeStatus startFinal() {
    NodeServices& c = ctx(*this);
    KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the trolley is no longer known");
    final_ = true;
    coarse_ = false;
    // From the newest estimate: straight along the trolley's heading to the
    // grasp pose (the trolley's own returns do not stop the robot now).
    const Pose2 grasp = c.selector.graspPose(k->pose);
    const Vec2 along(std::cos(grasp.yaw), std::sin(grasp.yaw));
    const double distance = along.dot(grasp.position() - c.state.pose.position());
    if (distance <= 0.02) {
      started_ = false;
      return NodeStatus::SUCCESS;
    }
    c.safety_ignore = {c.trolleyFootprint(k->pose, c.skills.manipulation.approach_ignore_margin)};
    c.approach_touch = false;
    char buf[200];
    std::snprintf(buf, sizeof buf, "final approach to trolley %d at (%.2f, %.2f, %.2f): %.2f m from (%.2f, %.2f, %.2f)",
                  k->id, k->pose.x, k->pose.y, k->pose.yaw, distance, c.state.pose.x, c.state.pose.y, c.state.pose.yaw);
    c.log(buf);
    started_ = true;
    c.active_node = fullPath();
    c.navigator.startApproach(c.state.pose, grasp);
    return NodeStatus::RUNNING;
  }
  /// The safety guard stopped the final approach with the trolley's frame
  /// just ahead: the estimate was too deep, and the handle is at the gripper.
  NodeStatus touched() {
    NodeServices& c = ctx(*this);
    c.navigator.cancel();
    c.safety_ignore.clear();
    c.approach_touch = false;
    started_ = false;
    KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the trolley is no longer known");
    const Pose2 grasp = c.selector.graspPose(k->pose);
    const Vec2 along(std::cos(grasp.yaw), std::sin(grasp.yaw));
    const double short_by = along.dot(grasp.position() - c.state.pose.position());
    const double most = c.skills.manipulation.approach_ignore_margin;
    if (short_by > most) {  // something low in front of the trolley, not its frame where it could be
      char why[200];
      std::snprintf(why, sizeof why,
                    "stopped %.2f m short of the grasp pose by a low return in the trolley's outline (more than "
                    "%.2f m: not its frame)",
                    short_by, most);
      return fail("safety_stop", why);
    }
    // The trolley stands that much nearer than its estimate: so the grasp
    // takes it, and the held load's outline covers its returns (left where
    // the estimate was, its near rail stopped the return at once).
    const Vec2 nearer = k->pose.position() - along * short_by;
    k->pose = {nearer.x(), nearer.y(), k->pose.yaw};
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "final approach to %s stopped with the trolley's frame %.0f cm ahead, %.2f m short of the grasp "
                  "pose: there",
                  describe(target_).c_str(), 100.0 * c.skills.manipulation.approach_contact, short_by);
    c.log(buf);
    return NodeStatus::SUCCESS;
  }
  /// The trolley is not where it was seen: nothing to approach (its reason says why).
  NodeStatus gone() {
    started_ = false;
    setError(*this, "trolley_gone", trolley()->reason);
    ctx(*this).log("approach to " + describe(target_) + " ended: the trolley is gone");
    return NodeStatus::FAILURE;
  }
  NodeStatus fail(const std::string& code, const std::string& why) {
    NodeServices& c = ctx(*this);
    started_ = false;
    setError(*this, code, why);
    if (KnownTrolley* k = trolley()) k->reason = "approach failed: " + why;
    c.log("approach to " + describe(target_) + " failed: " + why);
    return NodeStatus::FAILURE;
  }
  Target target_;
  bool final_ = false;
  bool looking_ = false, looked_ = false;
  bool coarse_ = false;     ///< the coarse request (pre-grasp poses, the look) is the navigation
  bool announced_ = false;  ///< its result has been looked at
  int look_index_ = -1;     ///< the look's place among its candidates (-1: none)
};

}  // namespace

void registerApproachTrolley(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ApproachTrolley>(f, "ApproachTrolley", bt::NodeType::ACTION,
                           "coarse-to-fine: the pre-grasp pose, then straight to the handle", c);
}

}  // namespace trolleybot::nodes
