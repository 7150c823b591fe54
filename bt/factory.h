#pragma once
/// The factory that knows every node type (with its ports, as Groot2's
/// TreeNodesModel lists them) and builds trees from BehaviorTree.CPP v4 XML;
/// the Tree it returns owns the nodes and their blackboards. Every load error
/// names the file, the line, the node path and what was expected.

#include <functional>
#include <set>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bt/tree_node.h"

namespace trolleybot::bt {

/// A malformed tree: XML syntax, unknown node, bad port, wrong children...
class TreeLoadError : public std::runtime_error {
 public:
  TreeLoadError(const std::string& file, int line, const std::string& path, const std::string& what);
  std::string file;
  int line;
  std::string node_path;
};

struct NodeManifest {
  std::string id;
  NodeType type = NodeType::ACTION;
  PortsList ports;
  std::string description;
  int min_children = 0;
  int max_children = 0;  ///< -1: unbounded
};

class Tree {
 public:
  Tree();
  ~Tree();
  Tree(Tree&&) noexcept;
  Tree& operator=(Tree&&) noexcept;

  /// Ticks the root once. An exception escaping a node halts the tree and is
  /// rethrown as NodeExecutionError naming that node's path.
  NodeStatus tickOnce();
  /// Halts every running node, root to leaves, and resets all to IDLE.
  void haltTree();
  TreeNode* rootNode() const { return root_; }
  Blackboard::Ptr rootBlackboard() const { return root_blackboard_; }
  const std::vector<std::unique_ptr<TreeNode>>& nodes() const { return nodes_; }
  TreeContext& context() { return *context_; }
  /// Adds a status observer (loggers).
  void subscribe(TreeContext::Observer observer);
  /// The instantiated tree as BT.CPP v4 XML with _uid and _fullpath
  /// metadata, one <BehaviorTree> per subtree instance, then the models
  /// (what Groot2 expects at the head of a .btlog).
  std::string toXml(bool with_models) const;
  const std::string& mainTreeID() const { return main_tree_id_; }

 private:
  friend class BehaviorTreeFactory;
  std::vector<std::unique_ptr<TreeNode>> nodes_;
  std::vector<Blackboard::Ptr> blackboards_;
  TreeNode* root_ = nullptr;
  Blackboard::Ptr root_blackboard_;
  std::unique_ptr<TreeContext> context_;
  std::string main_tree_id_;
  std::string models_xml_;
  std::map<const TreeNode*, std::map<std::string, std::string>> attributes_;  // as written in the XML
};

class BehaviorTreeFactory {
 public:
  using Builder = std::function<std::unique_ptr<TreeNode>(const std::string& name, const NodeConfig& config)>;

  /// With every built-in node registered.
  BehaviorTreeFactory();

  void registerBuilder(const NodeManifest& manifest, Builder builder);
  /// T has a constructor (name, config) and `static PortsList providedPorts()`.
  template <typename T>
  void registerNodeType(const std::string& id, const std::string& description = "");
  /// A synchronous action from a function.
  void registerSimpleAction(const std::string& id, std::function<NodeStatus(TreeNode&)> fn, PortsList ports = {});
  void registerSimpleCondition(const std::string& id, std::function<NodeStatus(TreeNode&)> fn, PortsList ports = {});
  void registerScriptingEnum(const std::string& name, int64_t value) { enums_[name] = value; }

  const std::map<std::string, NodeManifest>& manifests() const { return manifests_; }
  /// The TreeNodesModel XML of every registered node (a Groot2 palette);
  /// built-ins are included only when `include_builtins`.
  std::string treeNodesModelXml(bool include_builtins) const;
  bool isBuiltin(const std::string& id) const { return builtins_.count(id) > 0; }

  /// Loads a tree. `main_tree` overrides main_tree_to_execute. The clock
  /// drives Timeout, Delay, Sleep and RateController (a steady clock when null).
  Tree createTreeFromFile(const std::string& path, const std::string& main_tree = "",
                          Blackboard::Ptr blackboard = nullptr, const Clock* clock = nullptr) const;
  Tree createTreeFromText(const std::string& xml, const std::string& main_tree = "",
                          Blackboard::Ptr blackboard = nullptr, const Clock* clock = nullptr,
                          const std::string& source = "<text>", const std::string& base_dir = ".") const;

 private:
  struct Impl;
  std::map<std::string, NodeManifest> manifests_;
  std::map<std::string, Builder> builders_;
  std::set<std::string> builtins_;
  ScriptingEnums enums_;
};

template <typename T>
void BehaviorTreeFactory::registerNodeType(const std::string& id, const std::string& description) {
  NodeManifest m;
  m.id = id;
  m.ports = T::providedPorts();
  m.description = description;
  NodeConfig probe_config;
  // The node kind comes from the class hierarchy.
  if constexpr (std::is_base_of_v<ControlNode, T>) {
    m.type = NodeType::CONTROL;
    m.min_children = 1;
    m.max_children = -1;
  } else if constexpr (std::is_base_of_v<DecoratorNode, T>) {
    m.type = NodeType::DECORATOR;
    m.min_children = m.max_children = 1;
  } else if constexpr (std::is_base_of_v<ConditionNode, T>) {
    m.type = NodeType::CONDITION;
  } else {
    m.type = NodeType::ACTION;
  }
  registerBuilder(m, [](const std::string& name, const NodeConfig& config) {
    return std::unique_ptr<TreeNode>(new T(name, config));
  });
}

}  // namespace trolleybot::bt
