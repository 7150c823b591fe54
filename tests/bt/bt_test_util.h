#pragma once
// Helpers for behavior-tree tests: test nodes and a ticking harness on a
// simulated clock.

#include <map>
#include <string>

#include "bt/factory.h"
#include "common/clock.h"

namespace trolleybot::bt::testing {

/// Counts of callbacks per node name, shared by the test nodes.
struct Calls {
  std::map<std::string, int> start, running, halted, ticks;
  void clear() { *this = Calls{}; }
};
inline Calls& calls() {
  static Calls c;
  return c;
}

/// RUNNING for `duration` ticks after the first, then `result`.
class AsyncAction : public StatefulActionNode {
 public:
  using StatefulActionNode::StatefulActionNode;
  static PortsList providedPorts() {
    return {InputPort<int>("duration", "2", "ticks spent RUNNING"), InputPort<NodeStatus>("result", "SUCCESS", "")};
  }
  NodeStatus onStart() override {
    ++calls().start[name()];
    left_ = requireInput<int>("duration");
    return left_ <= 0 ? requireInput<NodeStatus>("result") : NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    ++calls().running[name()];
    return --left_ <= 0 ? requireInput<NodeStatus>("result") : NodeStatus::RUNNING;
  }
  void onHalted() override { ++calls().halted[name()]; }

 private:
  int left_ = 0;
};

/// Throws from its tick.
class Thrower : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override { throw std::runtime_error("sensor exploded"); }
};

inline BehaviorTreeFactory& factory() {
  static BehaviorTreeFactory shared = [] {
    BehaviorTreeFactory f;
    f.registerNodeType<AsyncAction>("AsyncAction");
    f.registerNodeType<Thrower>("Thrower");
    f.registerSimpleAction("Count", [](TreeNode& n) {
      ++calls().ticks[n.name()];
      return NodeStatus::SUCCESS;
    });
    f.registerScriptingEnum("RED", 1);
    f.registerScriptingEnum("GREEN", 2);
    f.registerScriptingEnum("BLUE", 3);
    return f;
  }();
  return shared;
}

/// A loaded tree and its clock.
struct Harness {
  SimClock clock;
  Tree tree;
  explicit Harness(const std::string& body, const std::string& extra_trees = "") {
    calls().clear();
    tree = factory().createTreeFromText(
        "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\"><BehaviorTree ID=\"Main\">" + body + "</BehaviorTree>" +
            extra_trees + "</root>",
        "", nullptr, &clock, "test.xml");
  }
  NodeStatus tick(double dt = 0.01) {
    const NodeStatus s = tree.tickOnce();
    clock.advance(dt);
    return s;
  }
  /// Ticks until not RUNNING (at most n); returns the last status.
  NodeStatus run(int n = 1000, double dt = 0.01) {
    NodeStatus s = NodeStatus::IDLE;
    for (int i = 0; i < n; ++i) {
      s = tick(dt);
      if (s != NodeStatus::RUNNING) break;
    }
    return s;
  }
  Any bb(const std::string& key) {
    auto v = tree.rootBlackboard()->get(key);
    return v ? *v : Any();
  }
};

}  // namespace trolleybot::bt::testing
