#include "bt/tree_node.h"

namespace trolleybot::bt {

TreeNode::TreeNode(std::string name, NodeConfig config) : name_(std::move(name)), config_(std::move(config)) {}

void TreeNode::setStatus(NodeStatus s) {
  const NodeStatus prev = status_;
  status_ = s;
  if (prev != s) notify(prev, s);
}

void TreeNode::notify(NodeStatus prev, NodeStatus next) const {
  if (!config_.context) return;
  const double t = config_.context->now();
  for (const auto& obs : config_.context->observers) obs(t, *this, prev, next);
}

std::optional<NodeStatus> TreeNode::checkPreConditions() {
  auto& bb = *config_.blackboard;
  const ScriptingEnums* enums = config_.context ? &config_.context->enums : nullptr;
  for (size_t i = 0; i < config_.pre.size(); ++i) {
    const auto& script = config_.pre[i];
    if (!script) continue;
    const PreCond id = static_cast<PreCond>(i);
    if (status_ == NodeStatus::IDLE || status_ == NodeStatus::SKIPPED) {
      const bool value = script->evaluate(bb, enums).truthy();
      if (value) {
        if (id == PreCond::kFailureIf) return NodeStatus::FAILURE;
        if (id == PreCond::kSuccessIf) return NodeStatus::SUCCESS;
        if (id == PreCond::kSkipIf) return NodeStatus::SKIPPED;
      } else if (id == PreCond::kWhile) {
        return NodeStatus::SKIPPED;
      }
    } else if (status_ == NodeStatus::RUNNING && id == PreCond::kWhile) {
      if (!script->evaluate(bb, enums).truthy()) {
        haltNode();
        return NodeStatus::SKIPPED;
      }
    }
  }
  return std::nullopt;
}

void TreeNode::runPostConditions(NodeStatus s) {
  auto run = [&](PostCond c) {
    const auto& script = config_.post[static_cast<size_t>(c)];
    if (script) script->evaluate(*config_.blackboard, config_.context ? &config_.context->enums : nullptr);
  };
  if (s == NodeStatus::SUCCESS)
    run(PostCond::kOnSuccess);
  else if (s == NodeStatus::FAILURE)
    run(PostCond::kOnFailure);
  if (isStatusCompleted(s)) run(PostCond::kPost);
}

NodeStatus TreeNode::executeTick() {
  NodeStatus next;
  try {
    if (auto pre = checkPreConditions()) {
      next = *pre;
    } else {
      next = tick();
      if (next == NodeStatus::IDLE) throw LogicError("tick() returned IDLE");
      if (next == NodeStatus::RUNNING && dynamic_cast<SyncActionNode*>(this))
        throw LogicError("a synchronous action must not return RUNNING");
    }
    runPostConditions(next);
  } catch (const NodeExecutionError&) {
    throw;
  } catch (const std::exception& e) {
    // Named once: requireInput's message already starts with the path.
    const std::string what = e.what(), prefix = fullPath() + ": ";
    throw NodeExecutionError(fullPath(), what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
  // A skipped node stays IDLE; the observers still hear of the skip.
  if (next == NodeStatus::SKIPPED) {
    if (status_ != NodeStatus::IDLE) setStatus(NodeStatus::IDLE);
    notify(NodeStatus::IDLE, NodeStatus::SKIPPED);
  } else {
    setStatus(next);
  }
  afterTick();
  return next;
}

void TreeNode::haltNode() {
  halt();
  const auto& script = config_.post[static_cast<size_t>(PostCond::kOnHalted)];
  if (script) script->evaluate(*config_.blackboard, config_.context ? &config_.context->enums : nullptr);
}

std::optional<Any> TreeNode::getInputAny(const std::string& port, std::string* error) const {
  auto fail = [&](const std::string& why) -> std::optional<Any> {
    if (error) *error = why;
    return std::nullopt;
  };
  const PortInfo* info = nullptr;
  if (config_.manifest) {
    auto m = config_.manifest->find(port);
    if (m != config_.manifest->end()) info = &m->second;
  }
  std::string value;
  auto it = config_.ports.find(port);
  if (it != config_.ports.end()) {
    value = it->second;
  } else {
    if (!info) return fail("port '" + port + "' is not declared by " + registrationID());
    if (!info->default_value) return fail("port '" + port + "' has no value and no default");
    value = *info->default_value;
  }
  if (auto key = blackboardKey(value, port)) {
    auto v = config_.blackboard->get(*key);
    if (!v) return fail("port '" + port + "': blackboard entry '" + *key + "' not found");
    // A literal was checked at load; what the blackboard holds is checked now.
    if (info && !info->allowed_values.empty()) {
      const std::string why = checkAllowedValue(*info, v->toString());
      if (!why.empty()) return fail("port '" + port + "': " + why + " (from blackboard entry '" + *key + "')");
    }
    return v;
  }
  return Any(value);
}

bool TreeNode::setOutput(const std::string& port, Any value) {
  std::string target;
  auto it = config_.ports.find(port);
  if (it != config_.ports.end()) {
    target = it->second;
  } else if (config_.manifest) {
    auto m = config_.manifest->find(port);
    if (m == config_.manifest->end() || !m->second.default_value) return false;
    target = *m->second.default_value;
  } else {
    return false;
  }
  auto key = blackboardKey(target, port);
  if (!key) return false;
  config_.blackboard->set(*key, std::move(value));
  return true;
}

NodeStatus StatefulActionNode::tick() {
  const NodeStatus initial = status();
  if (initial == NodeStatus::IDLE) {
    const NodeStatus s = onStart();
    if (s == NodeStatus::IDLE) throw LogicError(fullPath() + ": onStart() must not return IDLE");
    return s;
  }
  if (initial == NodeStatus::RUNNING) {
    const NodeStatus s = onRunning();
    if (s == NodeStatus::IDLE) throw LogicError(fullPath() + ": onRunning() must not return IDLE");
    return s;
  }
  return initial;
}

void StatefulActionNode::halt() {
  if (status() == NodeStatus::RUNNING) onHalted();
  resetStatus();
}

void ControlNode::haltChild(size_t i) {
  TreeNode* c = children_.at(i);
  if (c->status() == NodeStatus::RUNNING) c->haltNode();
  c->resetStatus();
}

void ControlNode::haltChildren() {
  for (size_t i = 0; i < children_.size(); ++i) haltChild(i);
}

void ControlNode::halt() {
  haltChildren();
  resetStatus();
}

void DecoratorNode::resetChild() {
  if (!child_) return;
  if (child_->status() == NodeStatus::RUNNING) child_->haltNode();
  child_->resetStatus();
}

void DecoratorNode::afterTick() {
  if (child_ && isStatusCompleted(child_->status())) child_->resetStatus();
}

void DecoratorNode::halt() {
  resetChild();
  resetStatus();
}

NodeStatus SubTreeNode::tick() {
  if (status() == NodeStatus::IDLE) setStatus(NodeStatus::RUNNING);
  const NodeStatus s = child_->executeTick();
  if (isStatusCompleted(s)) resetChild();
  return s;
}

}  // namespace trolleybot::bt
