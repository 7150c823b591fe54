// The built-in nodes of BehaviorTree.CPP v4 (controls, decorators, actions)
// and the four Nav2 nodes mission trees need, with the same IDs, port names,
// defaults and semantics; each kind lives in its own file.

#include "bt/builtin_nodes.h"

namespace trolleybot::bt {

namespace builtin {

std::optional<Script> literalScript(const NodeConfig& cfg, const std::string& port) {
  auto it = cfg.ports.find(port);
  if (it == cfg.ports.end() || blackboardKey(it->second, port)) return std::nullopt;
  return Script::parse(it->second);
}

}  // namespace builtin

void registerBuiltinNodes(BehaviorTreeFactory& factory) {
  builtin::registerControlNodes(factory);
  builtin::registerDecoratorNodes(factory);
  builtin::registerActionNodes(factory);
  builtin::registerNav2Nodes(factory);
}

}  // namespace trolleybot::bt
