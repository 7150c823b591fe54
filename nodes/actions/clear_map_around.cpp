// ClearMapAround: a recovery (Nav2's ClearCostmapAroundRobot, kept to
// evidence): within `radius` of the robot, forgets the occupied cells and
// obstacles that the newest scan sees through — a person who stood in the
// way, a trolley pushed off — so that the next plan uses what is there now.
// What the scan still sees stays; the robot's own footprint, and its load's
// when it holds one, is cleared outright (it stands there). SUCCESS, with
// the cells cleared in the events and on `cleared`.

#include <cstdio>

#include "bt/builtin_nodes.h"
#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

class ClearMapAround : public bt::SyncActionNode, WithContext {
 public:
  ClearMapAround(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : SyncActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<double>("radius", "3.0", "[m] around the robot's rear axle"),
            bt::OutputPort<int>("cleared", "map cells cleared")};
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    const auto r = bt::builtin::literalPort<double>(cfg, "radius");
    if (r && !(*r > 0.0 && *r <= 50.0)) return "radius must be in (0, 50] m, got " + cfg.ports.at("radius");
    return "";
  }
  bt::NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    const double radius = requireInput<double>("radius");
    const Pose2& pose = c.state.pose;
    const int cleared = c.mapper.clearSeenFree(pose.position(), radius);
    // Where the robot and its load stand is free, whatever the map says:
    // someone who stood beside them left cells there that no beam can clear
    // (the load shadows them, the sensor's near zone passes over them).
    c.mapper.clearArea(transformPolygon(pose, c.model.base.footprint()));
    if (c.holding()) c.mapper.clearArea(c.trolleyFootprint(c.heldLoadPose(), 0.0));
    setOutput("cleared", cleared);
    char buf[120];
    std::snprintf(buf, sizeof buf, "cleared %d map cells within %.1f m that the newest scan sees through", cleared,
                  radius);
    c.log(buf);
    return bt::NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerClearMapAround(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<ClearMapAround>(f, "ClearMapAround", bt::NodeType::ACTION,
                          "recovery: forget what the map holds near the robot and the newest scan sees through", c);
}

}  // namespace trolleybot::nodes
