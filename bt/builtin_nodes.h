#pragma once
// Private to bt/: the built-in nodes are registered by kind, one file each
// (control_nodes.cpp, decorator_nodes.cpp, action_nodes.cpp, nav2_nodes.cpp).

#include <optional>
#include <string>

#include "bt/factory.h"

namespace trolleybot::bt::builtin {

/// A script given literally on a port, parsed once when the node is built (a
/// syntax error is then a load error); nullopt when the port names a
/// blackboard entry, read at tick time.
std::optional<Script> literalScript(const NodeConfig& cfg, const std::string& port);

/// The value of a port given literally in the XML (or its default when the
/// XML omits it), for load-time checks; nullopt when the port reads the
/// blackboard (checked when ticked) or has no value.
template <typename T>
std::optional<T> literalPort(const NodeConfig& cfg, const std::string& port) {
  std::string text;
  if (auto it = cfg.ports.find(port); it != cfg.ports.end()) {
    if (blackboardKey(it->second, port)) return std::nullopt;
    text = it->second;
  } else if (cfg.manifest) {
    auto m = cfg.manifest->find(port);
    if (m == cfg.manifest->end() || !m->second.default_value) return std::nullopt;
    text = *m->second.default_value;
  } else {
    return std::nullopt;
  }
  return convertFromString<T>(text);
}

/// `port`, marked as holding a script (Script's code): its `key := ...`
/// count as writes in the load-time data-flow check.
inline std::pair<std::string, PortInfo> scriptPort(std::pair<std::string, PortInfo> port) {
  port.second.is_script = true;
  return port;
}
/// `port`, marked as naming the entry the node writes (SetBlackboard's
/// output_key, literal or "{key}"): a write, not a read, for that check.
inline std::pair<std::string, PortInfo> writtenKeyPort(std::pair<std::string, PortInfo> port) {
  port.second.names_written_key = true;
  return port;
}

/// Registers a control node type with its bounds on the number of children.
template <typename T>
void registerControl(BehaviorTreeFactory& f, const std::string& id, int min_children, int max_children,
                     const std::string& description = "") {
  NodeManifest m{id, NodeType::CONTROL, T::providedPorts(), description, min_children, max_children, {}};
  if constexpr (kHasLoadCheck<T>) m.load_check = &T::loadCheck;
  f.registerBuilder(
      m, [](const std::string& name, const NodeConfig& cfg) { return std::unique_ptr<TreeNode>(new T(name, cfg)); });
}

void registerControlNodes(BehaviorTreeFactory& f);
void registerDecoratorNodes(BehaviorTreeFactory& f);
void registerActionNodes(BehaviorTreeFactory& f);
void registerNav2Nodes(BehaviorTreeFactory& f);

}  // namespace trolleybot::bt::builtin
