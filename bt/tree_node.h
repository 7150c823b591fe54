#pragma once
/// Tree nodes with BehaviorTree.CPP v4 semantics: executeTick() with the
/// pre-conditions (_failureIf, _successIf, _skipIf, _while) and post-conditions
/// (_onSuccess, _onFailure, _post, _onHalted), halting, typed ports read from
/// literals or the blackboard, and the node kinds: actions (sync and
/// stateful), conditions, controls, decorators, subtrees.

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "bt/basic_types.h"
#include "bt/blackboard.h"
#include "bt/script.h"
#include "common/clock.h"

namespace trolleybot::bt {

class TreeNode;

/// Per-tree context every node sees: time, enums, status observers.
struct TreeContext {
  const Clock* clock = nullptr;
  ScriptingEnums enums;
  using Observer = std::function<void(double stamp, const TreeNode& node, NodeStatus prev, NodeStatus next)>;
  std::vector<Observer> observers;
  double now() const { return clock ? clock->now() : 0.0; }
  /// Set by a node that returned RUNNING only to hand back the flow: the
  /// ticking loop ticks again at once instead of waiting (BT.CPP's wake-up).
  bool wake_up = false;
};

enum class PreCond { kFailureIf = 0, kSuccessIf, kSkipIf, kWhile };
enum class PostCond { kOnSuccess = 0, kOnFailure, kPost, kOnHalted };

/// How a node instance is wired: its ports' strings, blackboard, scripts.
struct NodeConfig {
  Blackboard::Ptr blackboard;
  std::map<std::string, std::string> ports;  ///< port name -> literal or "{key}"
  const PortsList* manifest = nullptr;
  TreeContext* context = nullptr;
  std::string registration_id;
  std::string path;  ///< e.g. "MainTree/Sequence/Fetch"
  uint16_t uid = 0;
  std::array<std::optional<Script>, 4> pre;
  std::array<std::optional<Script>, 4> post;
};

class TreeNode {
 public:
  TreeNode(std::string name, NodeConfig config);
  virtual ~TreeNode() = default;
  TreeNode(const TreeNode&) = delete;
  TreeNode& operator=(const TreeNode&) = delete;

  /// Ticks with pre/post conditions; the status to give the parent.
  NodeStatus executeTick();
  /// halt() plus the _onHalted script.
  void haltNode();
  virtual void halt() = 0;
  virtual NodeType type() const = 0;

  NodeStatus status() const { return status_; }
  void resetStatus() { setStatus(NodeStatus::IDLE); }
  const std::string& name() const { return name_; }
  const std::string& registrationID() const { return config_.registration_id; }
  const std::string& fullPath() const { return config_.path; }
  uint16_t UID() const { return config_.uid; }
  const NodeConfig& config() const { return config_; }
  NodeConfig& config() { return config_; }
  double now() const { return config_.context ? config_.context->now() : 0.0; }
  void emitWakeUpSignal() {
    if (config_.context) config_.context->wake_up = true;
  }

  /// Reads an input port: a literal converted to T, or the blackboard value
  /// its "{key}" names; a port missing from the XML takes its default.
  /// nullopt with `error` set when the port or the entry is missing or does
  /// not convert.
  template <typename T>
  std::optional<T> getInput(const std::string& port, std::string* error = nullptr) const;
  /// As getInput but throws RuntimeError naming the node and the port.
  template <typename T>
  T requireInput(const std::string& port) const;
  /// Writes an output port's blackboard entry; false when it is not remapped.
  bool setOutput(const std::string& port, Any value);

  /// The port's raw value: the literal as a string, or the blackboard value.
  std::optional<Any> getInputAny(const std::string& port, std::string* error = nullptr) const;

  template <typename T>
  static T castTo(const Any& value, const ScriptingEnums* enums);

 protected:
  virtual NodeStatus tick() = 0;
  /// Called by executeTick() once this node's new status is set (not when
  /// tick() or a condition threw): where a kind of node applies a rule to
  /// every node of that kind (DecoratorNode resets a finished child).
  virtual void afterTick() {}
  void setStatus(NodeStatus s);
  void notify(NodeStatus prev, NodeStatus next) const;

 private:
  std::optional<NodeStatus> checkPreConditions();
  void runPostConditions(NodeStatus s);

  std::string name_;
  NodeConfig config_;
  NodeStatus status_ = NodeStatus::IDLE;
};

/// Leaves: ticked directly, no children.
class LeafNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
};

/// A synchronous action: tick() returns SUCCESS or FAILURE, never RUNNING.
class SyncActionNode : public LeafNode {
 public:
  using LeafNode::LeafNode;
  NodeType type() const override { return NodeType::ACTION; }
  void halt() override { resetStatus(); }
};

/// An exception escaping a node's tick, with the path of the node it escaped.
class NodeExecutionError : public RuntimeError {
 public:
  NodeExecutionError(const std::string& node_path, const std::string& what)
      : RuntimeError(node_path + ": " + what), path(node_path) {}
  std::string path;
};

/// An asynchronous action: onStart() on the first tick, onRunning() while
/// RUNNING, onHalted() if halted while RUNNING.
class StatefulActionNode : public LeafNode {
 public:
  using LeafNode::LeafNode;
  NodeType type() const override { return NodeType::ACTION; }
  virtual NodeStatus onStart() = 0;
  virtual NodeStatus onRunning() = 0;
  virtual void onHalted() = 0;
  void halt() final;

 protected:
  NodeStatus tick() final;
};

class ConditionNode : public LeafNode {
 public:
  using LeafNode::LeafNode;
  NodeType type() const override { return NodeType::CONDITION; }
  void halt() override { resetStatus(); }
};

class ControlNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  NodeType type() const override { return NodeType::CONTROL; }
  void addChild(TreeNode* child) { children_.push_back(child); }
  const std::vector<TreeNode*>& children() const { return children_; }
  size_t childrenCount() const { return children_.size(); }
  /// Halts the RUNNING children and resets every child to IDLE, then itself.
  void halt() override;
  void haltChild(size_t i);
  void haltChildren();
  void resetChildren() { haltChildren(); }

 protected:
  std::vector<TreeNode*> children_;
};

/// A node with one child. As BT.CPP v4's DecoratorNode::executeTick(), a
/// child that has finished (SUCCESS or FAILURE) is reset to IDLE after every
/// tick, so that the next tick starts it afresh: a decorator never sees a
/// stateful child's old result again, whether or not its tick() resets it.
class DecoratorNode : public TreeNode {
 public:
  using TreeNode::TreeNode;
  NodeType type() const override { return NodeType::DECORATOR; }
  void setChild(TreeNode* child) { child_ = child; }
  TreeNode* child() const { return child_; }
  void halt() override;
  void resetChild();

 protected:
  void afterTick() override;

  TreeNode* child_ = nullptr;
};

/// The instance of a <SubTree>: its child is the subtree's root.
class SubTreeNode : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  NodeType type() const override { return NodeType::SUBTREE; }
  const std::string& subtreeID() const { return subtree_id_; }
  void setSubtreeID(std::string id) { subtree_id_ = std::move(id); }

 protected:
  NodeStatus tick() override;

 private:
  std::string subtree_id_;
};

// ---------------------------------------------------------------------------

template <typename T>
T TreeNode::castTo(const Any& a, const ScriptingEnums* enums) {
  if constexpr (std::is_same_v<T, std::string>) {
    return a.toString();
  } else if constexpr (std::is_same_v<T, Any>) {
    return a;
  } else if constexpr (std::is_same_v<T, bool>) {
    if (a.isString()) return convertFromString<bool>(a.toString());
    if (a.isNumber()) return a.truthy();
    throw RuntimeError("value is not a bool");
  } else if constexpr (std::is_arithmetic_v<T>) {
    if (a.isString()) {
      const std::string s = a.toString();
      if (enums && std::is_integral_v<T>) {
        auto it = enums->find(s);
        if (it != enums->end()) return static_cast<T>(it->second);
      }
      return convertFromString<T>(s);
    }
    if (a.isNumber()) {
      if constexpr (std::is_integral_v<T>) return static_cast<T>(a.toInt());
      return static_cast<T>(a.toDouble());
    }
    throw RuntimeError("value of type " + Converters::name(a.type()) + " is not a number");
  } else {
    if (a.type() == std::type_index(typeid(T))) return std::any_cast<T>(a.raw());
    if (a.isString()) return convertFromString<T>(a.toString());
    throw RuntimeError("value of type " + Converters::name(a.type()) + " is not a " + Converters::name(typeid(T)));
  }
}

template <typename T>
std::optional<T> TreeNode::getInput(const std::string& port, std::string* error) const {
  auto raw = getInputAny(port, error);
  if (!raw) return std::nullopt;
  try {
    return castTo<T>(*raw, config_.context ? &config_.context->enums : nullptr);
  } catch (const std::exception& e) {
    if (error) *error = "port '" + port + "': " + e.what();
    return std::nullopt;
  }
}

template <typename T>
T TreeNode::requireInput(const std::string& port) const {
  std::string error;
  auto v = getInput<T>(port, &error);
  if (!v) throw RuntimeError(fullPath() + ": " + error);
  return *v;
}

}  // namespace trolleybot::bt
