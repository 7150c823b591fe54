#pragma once
/// The factory that knows every node type (with its ports, as Groot2's
/// TreeNodesModel lists them) and builds trees from BehaviorTree.CPP v4 XML;
/// the Tree it returns owns the nodes and their blackboards. Every load error
/// names the file, the line, the node path and what was expected.

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "bt/tree_node.h"

namespace trolleybot::bt {

/// A malformed tree: XML syntax, unknown node, bad port, wrong children, a
/// port reading an entry nothing wrote...
class TreeLoadError : public std::runtime_error {
 public:
  TreeLoadError(const std::string& file, int line, const std::string& path, const std::string& what);
  /// Several defects found by one check (the data-flow check reports every
  /// one): what() lists them one a line; file, line and node_path are the
  /// first one's.
  explicit TreeLoadError(const std::vector<TreeLoadError>& all);
  std::string file;
  int line;
  std::string node_path;
  /// Each defect as "file:line: path: what" (one, unless several were found).
  std::vector<std::string> defects;
};

/// Checks a node's configuration when the tree is loaded (literal port values
/// against each other and the number of children): "" when fine, otherwise
/// what is wrong. Ports that name a blackboard entry are checked when ticked.
using LoadCheck = std::function<std::string(const NodeConfig& config, int children)>;

struct NodeManifest {
  std::string id;
  NodeType type = NodeType::ACTION;
  PortsList ports;
  std::string description;
  int min_children = 0;
  int max_children = 0;  ///< -1: unbounded
  LoadCheck load_check;  ///< optional
};

/// True when T has `static std::string loadCheck(const NodeConfig&, int children)`.
template <typename T, typename = void>
inline constexpr bool kHasLoadCheck = false;
template <typename T>
inline constexpr bool kHasLoadCheck<T, std::void_t<decltype(&T::loadCheck)>> = true;

/// How deep elements (SubTrees included) may nest in one tree, and includes in
/// one another: building, ticking and halting recurse, so deeper input is a
/// load error rather than a stack overflow.
inline constexpr int kMaxTreeDepth = 256;
inline constexpr int kMaxIncludeDepth = 64;

/// A loaded tree. It owns its nodes, their blackboards and the port manifests
/// they read, so it may outlive the factory that built it. The Clock given to
/// the factory is not owned: it must outlive the tree (a null clock means the
/// process-wide steady clock, which always does).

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
  std::map<std::string, std::shared_ptr<const PortsList>> manifests_;         // what nodes' config.manifest points to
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

  /// Loads a tree. `main_tree` overrides main_tree_to_execute. Besides each
  /// element, the load checks the data flow: visiting the nodes in the order
  /// a first tick reaches them, every input port naming "{key}" must find it
  /// written before (by an output port, a script's `key := ...`, a SubTree
  /// remap of a written outer key) or already in `blackboard` (a mission's
  /// inputs), and every SubTree remap must name a key the subtree uses
  /// (unless _autoremap). The clock
  /// drives Timeout, Delay, Sleep and RateController (a steady clock when
  /// null); it is not copied and must outlive the tree.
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
  if constexpr (kHasLoadCheck<T>) m.load_check = &T::loadCheck;
  registerBuilder(m, [](const std::string& name, const NodeConfig& config) {
    return std::unique_ptr<TreeNode>(new T(name, config));
  });
}

}  // namespace trolleybot::bt
