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
        "unknown_trolley | no_room_behind | no_path | goal_blocked | start_blocked | safety_stop | following_failed");
    p.insert(bt::InputPort<Target>("target", "{target}", "a trolley target"));
    return p;
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    target_ = targetInput(*this);
    clearError(*this);
    const KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the target is no known trolley");
    final_ = false;
    looking_ = false;
    looked_ = false;
    const Pose2 pre = c.selector.preGraspPose(k->pose);
    // Near and lined up already (a retry): straight to the handle.
    if (lined_up(pre)) return startFinal();
    return startCoarse();
  }
  NodeStatus onRunning() override {
    NodeServices& c = ctx(*this);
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
        return fail(navigationErrorCode(), c.navigator.reason());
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
    NodeServices& c = ctx(*this);
    const KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the target is no known trolley");
    const Pose2 grasp = c.selector.graspPose(k->pose);
    std::string why = "no room behind the trolley for the pre-grasp pose", code = "no_room_behind";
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
          code = code_;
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
    return fail(code, why);
  }
  bool lined_up(const Pose2& pre) {
    const NodeServices& c = ctx(*this);
    const Pose2& r = c.state.pose;
    const Vec2 along(std::cos(pre.yaw), std::sin(pre.yaw));
    const Vec2 d = r.position() - pre.position();
    const double lateral = std::abs(along.x() * d.y() - along.y() * d.x());
    const double ahead = along.dot(d);
    return lateral < 0.1 && std::abs(wrapAngle(r.yaw - pre.yaw)) < 0.1 && ahead > -0.3 &&
           ahead < c.skills.mission.pre_grasp_distance;
  }
  NodeStatus startFinal() {
    NodeServices& c = ctx(*this);
    KnownTrolley* k = trolley();
    if (!k) return fail("unknown_trolley", "the trolley is no longer known");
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
    c.safety_ignore = {c.trolleyFootprint(k->pose, c.skills.mission.approach_ignore_margin)};
    char buf[200];
    std::snprintf(buf, sizeof buf, "final approach to trolley %d at (%.2f, %.2f, %.2f): %.2f m from (%.2f, %.2f, %.2f)",
                  k->id, k->pose.x, k->pose.y, k->pose.yaw, distance, c.state.pose.x, c.state.pose.y, c.state.pose.yaw);
    c.log(buf);
    started_ = true;
    c.active_node = fullPath();
    c.navigator.startApproach(c.state.pose, grasp);
    return NodeStatus::RUNNING;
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
};

}  // namespace

void registerApproachTrolley(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ApproachTrolley>(f, "ApproachTrolley", bt::NodeType::ACTION,
                           "coarse-to-fine: the pre-grasp pose, then straight to the handle", c);
}

}  // namespace trolleybot::nodes
