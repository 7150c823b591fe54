#pragma once
// Helpers for behavior-tree tests: test nodes and a ticking harness on a
// simulated clock.

#include <algorithm>
#include <map>
#include <string>
#include <vector>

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

/// Returns the statuses of its `statuses` port in turn, one a tick, the last
/// one again once they run out ("SUCCESS,RUNNING"): a child whose answers a
/// test dictates, RUNNING included. Counts ticks and halts while RUNNING.
class Replay : public LeafNode {
 public:
  using LeafNode::LeafNode;
  static PortsList providedPorts() { return {InputPort<std::string>("statuses", "SUCCESS", "")}; }
  NodeType type() const override { return NodeType::ACTION; }
  void halt() override {
    if (status() == NodeStatus::RUNNING) ++calls().halted[name()];
    resetStatus();
  }

 protected:
  NodeStatus tick() override {
    ++calls().ticks[name()];
    const std::string all = requireInput<std::string>("statuses");
    std::vector<std::string> items;
    for (size_t begin = 0;;) {
      const size_t comma = all.find(',', begin);
      items.push_back(all.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    const std::string& next = items[std::min(next_, items.size() - 1)];
    ++next_;
    return convertFromString<NodeStatus>(next);
  }

 private:
  size_t next_ = 0;
};

/// A decorator that only passes its child's status on, resetting nothing:
/// what the engine does to every decorator's child is all it gets.
class PassThrough : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override { return child_->executeTick(); }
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
    f.registerNodeType<Replay>("Replay");
    f.registerNodeType<PassThrough>("PassThrough");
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

/// A root blackboard holding the tree's inputs (the entries its scripts and
/// ports read that nothing in the tree writes): the load checks the data flow.
inline Blackboard::Ptr inputs(std::initializer_list<std::pair<std::string, Any>> entries) {
  Blackboard::Ptr bb = Blackboard::create();
  for (const auto& [key, value] : entries) bb->set(key, value);
  return bb;
}

/// A loaded tree and its clock.
struct Harness {
  SimClock clock;
  Tree tree;
  /// `blackboard`: the root blackboard, pre-filled with the tree's inputs.
  explicit Harness(const std::string& body, const std::string& extra_trees = "", Blackboard::Ptr blackboard = nullptr) {
    calls().clear();
    tree = factory().createTreeFromText(
        "<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\"><BehaviorTree ID=\"Main\">" + body + "</BehaviorTree>" +
            extra_trees + "</root>",
        "", std::move(blackboard), &clock, "test.xml");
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
