// The action and condition nodes of BehaviorTree.CPP v4 (AlwaysSuccess, Script,
// SetBlackboard, Sleep, ...).

#include <cmath>
#include <set>

#include "bt/builtin_nodes.h"

namespace trolleybot::bt::builtin {

namespace {

// ----------------------------------------------------------------- actions

template <NodeStatus kResult>
class Always : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override { return kResult; }
};

class ScriptNode : public SyncActionNode {
 public:
  ScriptNode(const std::string& name, const NodeConfig& cfg) : SyncActionNode(name, cfg) {
    script_ = literalScript(cfg, "code");
  }
  static PortsList providedPorts() {
    return {scriptPort(InputPort<std::string>("code", "Piece of code that can be parsed"))};
  }

 protected:
  NodeStatus tick() override {
    if (!script_) script_ = Script::parse(requireInput<std::string>("code"));
    script_->evaluate(*config().blackboard, &config().context->enums);
    return NodeStatus::SUCCESS;
  }

 private:
  std::optional<Script> script_;
};

class ScriptCondition : public ConditionNode {
 public:
  ScriptCondition(const std::string& name, const NodeConfig& cfg) : ConditionNode(name, cfg) {
    script_ = literalScript(cfg, "code");
  }
  static PortsList providedPorts() {
    return {scriptPort(InputPort<std::string>("code", "Piece of code that can be parsed. Must return false or true"))};
  }

 protected:
  NodeStatus tick() override {
    if (!script_) script_ = Script::parse(requireInput<std::string>("code"));
    return script_->evaluate(*config().blackboard, &config().context->enums).truthy() ? NodeStatus::SUCCESS
                                                                                      : NodeStatus::FAILURE;
  }

 private:
  std::optional<Script> script_;
};

class SetBlackboard : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() {
    return {InputPort("value", "Value to be written into the output_key"),
            writtenKeyPort(
                BidirectionalPort("output_key", "Name of the blackboard entry where the value should be written"))};
  }

 protected:
  NodeStatus tick() override {
    std::string key = config().ports.at("output_key");
    if (auto k = blackboardKey(key, "output_key")) key = *k;
    const std::string value = config().ports.at("value");
    if (auto src = blackboardKey(value, "value")) {
      auto v = config().blackboard->get(*src);
      if (!v) throw RuntimeError("SetBlackboard: blackboard entry '" + *src + "' not found");
      config().blackboard->set(key, *v);
    } else {
      config().blackboard->set(key, Any(value));
    }
    return NodeStatus::SUCCESS;
  }
};

class Sleep : public StatefulActionNode {
 public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() { return {InputPort<unsigned>("msec")}; }
  NodeStatus onStart() override {
    duration_ = requireInput<unsigned>("msec") / 1000.0;
    start_ = now();
    return duration_ <= 0.0 ? NodeStatus::SUCCESS : NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override { return now() - start_ >= duration_ ? NodeStatus::SUCCESS : NodeStatus::RUNNING; }
  void onHalted() override {}

 private:
  double start_ = 0.0, duration_ = 0.0;
};

}  // namespace

void registerActionNodes(BehaviorTreeFactory& f) {
  f.registerNodeType<Always<NodeStatus::SUCCESS>>("AlwaysSuccess");
  f.registerNodeType<Always<NodeStatus::FAILURE>>("AlwaysFailure");
  f.registerNodeType<ScriptNode>("Script");
  f.registerNodeType<ScriptCondition>("ScriptCondition");
  f.registerNodeType<SetBlackboard>("SetBlackboard");
  f.registerNodeType<Sleep>("Sleep");
}

}  // namespace trolleybot::bt::builtin
