// IsStuck: Nav2's progress check for the whole mission — SUCCESS once the
// robot has stayed within `radius` of where it is for `duration` (every
// way out failed, again and again). The first time, the reason goes to the
// events; the tree decides what to do (the shipped trees end the mission).

#include <cstdio>

#include "bt/builtin_nodes.h"
#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class IsStuck : public bt::ConditionNode, WithContext {
 public:
  IsStuck(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<double>("radius", "0.3", "[m] moving less than this from here is no progress"),
            bt::InputPort<double>("duration", "180", "[s] no progress this long is stuck")};
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    for (const char* port : {"radius", "duration"}) {
      const auto v = bt::builtin::literalPort<double>(cfg, port);
      if (v && !(*v > 0.0)) return std::string(port) + " must be positive, got " + cfg.ports.at(port);
    }
    return "";
  }
  NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    const double radius = requireInput<double>("radius"), duration = requireInput<double>("duration");
    const double since = c.motion.stillSince(radius);
    if (since < 0.0 || c.now - since <= duration) {
      logged_ = false;
      return NodeStatus::FAILURE;
    }
    if (!logged_) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "stuck: not moved %.2g m from (%.2f, %.2f) for %.0f s", radius,
                    c.motion.latest().x(), c.motion.latest().y(), c.now - since);
      c.log(buf);
      logged_ = true;
    }
    return NodeStatus::SUCCESS;
  }

 private:
  bool logged_ = false;
};

}  // namespace

void registerIsStuck(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<IsStuck>(f, "IsStuck", bt::NodeType::CONDITION,
                   "the robot has not moved radius from here for duration (the mission's progress check)", c);
}

}  // namespace trolleybot::nodes
