// ComputeViewpoint: a pose to look at a target from, for NavigateToPose —
// a proposal's viewpoint (Eq. 6, as the selection gave it), or for a
// frontier the most open pose within navigation.viewpoint_range that sees it
// over known floor (Navigator::viewpointNear: a room seen only through its
// door is looked into from the door).

#include <algorithm>

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Target;
using skills::TargetKind;

class ComputeViewpoint : public bt::SyncActionNode, WithContext {
 public:
  ComputeViewpoint(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : SyncActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("no_viewpoint");
    p.insert(bt::InputPort<Target>("target", "{target}", "a frontier or proposal target"));
    p.insert(bt::OutputPort<Pose2>("viewpoint", "the pose to look from (for NavigateToPose)"));
    return p;
  }
  NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    const Target t = targetInput(*this);
    std::optional<Pose2> v;
    if (t.kind == TargetKind::kProposal) {
      v = t.goal;
    } else if (t.kind == TargetKind::kFrontier) {
      const double range = c.skills.navigation.viewpoint_range;
      if (range > 0.0)
        v = c.navigator.viewpointNear(c.mapper.map(), t.point, c.state.pose.position(), std::min(1.0, range), range,
                                      c.holding());
    }
    if (!v) {
      setError(*this, "no_viewpoint", "no open pose within navigation.viewpoint_range sees " + describe(t));
      return NodeStatus::FAILURE;
    }
    clearError(*this);
    setOutput("viewpoint", *v);
    return NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerComputeViewpoint(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ComputeViewpoint>(f, "ComputeViewpoint", bt::NodeType::ACTION,
                            "a pose to look at a frontier or proposal from (for NavigateToPose)", c);
}

}  // namespace trolleybot::nodes
