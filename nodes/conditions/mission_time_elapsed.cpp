// MissionTimeElapsed: SUCCESS once the mission has run `seconds` of the
// robot's time — a budget a tree acts on (stop exploring, go home).

#include "bt/builtin_nodes.h"
#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class MissionTimeElapsed : public bt::ConditionNode, WithContext {
 public:
  MissionTimeElapsed(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : ConditionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<double>("seconds", "[s] of mission time (the robot's clock, from the start)")};
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    const auto v = bt::builtin::literalPort<double>(cfg, "seconds");
    if (v && !(*v >= 0.0)) return "seconds must be at least 0, got " + cfg.ports.at("seconds");
    return "";
  }
  NodeStatus tick() override {
    const NodeServices& c = ctx(*this);
    return c.now - c.start_time >= requireInput<double>("seconds") ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  }
};

}  // namespace

void registerMissionTimeElapsed(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<MissionTimeElapsed>(f, "MissionTimeElapsed", bt::NodeType::CONDITION,
                              "the mission has run for the given time", c);
}

}  // namespace trolleybot::nodes
