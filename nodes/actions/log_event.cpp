// LogEvent: one line in the mission's events (summary.json, the terminal):
// what a tree wants said, e.g. why it ends early.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

class LogEvent : public bt::SyncActionNode, WithContext {
 public:
  LogEvent(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : SyncActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<std::string>("message", "what happened (literal text or a blackboard entry)")};
  }
  bt::NodeStatus tick() override {
    ctx(*this).log(requireInput<std::string>("message"));
    return bt::NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerLogEvent(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<LogEvent>(f, "LogEvent", bt::NodeType::ACTION, "add a line to the mission's events", c);
}

}  // namespace trolleybot::nodes
