// The control nodes of BehaviorTree.CPP v4, with its IDs, ports and semantics.

#include <cmath>
#include <set>

#include "bt/builtin_nodes.h"
#include "common/text.h"

namespace trolleybot::bt::builtin {

namespace {

// ---------------------------------------------------------------- controls

/// Sequence (a child's SUCCESS moves on, FAILURE ends it) and Fallback (the
/// mirror image): the same loop with the roles of SUCCESS and FAILURE swapped.
template <NodeStatus kNext>
class Sequential : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }
  void halt() override {
    index_ = 0;
    skipped_ = 0;
    ControlNode::halt();
  }

 protected:
  static constexpr NodeStatus kEnd = kNext == NodeStatus::SUCCESS ? NodeStatus::FAILURE : NodeStatus::SUCCESS;
  NodeStatus tick() override {
    if (!isStatusActive(status())) skipped_ = 0;
    setStatus(NodeStatus::RUNNING);
    while (index_ < children_.size()) {
      const NodeStatus s = children_[index_]->executeTick();
      if (s == NodeStatus::RUNNING) return s;
      if (s == kEnd) {
        resetChildren();
        index_ = 0;
        return s;
      }
      if (s == NodeStatus::IDLE) throw LogicError("a child returned IDLE");
      ++index_;
      if (s == NodeStatus::SKIPPED) ++skipped_;
    }
    const bool all_skipped = skipped_ == children_.size();
    resetChildren();
    index_ = 0;
    skipped_ = 0;
    return all_skipped ? NodeStatus::SKIPPED : kNext;
  }

  size_t index_ = 0, skipped_ = 0;
};
using Sequence = Sequential<NodeStatus::SUCCESS>;
using Fallback = Sequential<NodeStatus::FAILURE>;

class SequenceWithMemory : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }
  // BT.CPP keeps the index on halt: that is the memory.
  void halt() override { ControlNode::halt(); }

 protected:
  NodeStatus tick() override {
    if (!isStatusActive(status())) skipped_ = 0;
    setStatus(NodeStatus::RUNNING);
    while (index_ < children_.size()) {
      const NodeStatus prev = children_[index_]->status();
      const NodeStatus s = children_[index_]->executeTick();
      switch (s) {
        case NodeStatus::RUNNING: return s;
        case NodeStatus::FAILURE:
          // The index is not reset: the next tick resumes at the failed child.
          for (size_t i = index_; i < children_.size(); ++i) haltChild(i);
          return s;
        case NodeStatus::SUCCESS:
          ++index_;
          if (prev == NodeStatus::IDLE && index_ < children_.size()) {
            emitWakeUpSignal();
            return NodeStatus::RUNNING;
          }
          break;
        case NodeStatus::SKIPPED:
          ++index_;
          ++skipped_;
          break;
        case NodeStatus::IDLE: throw LogicError("a child returned IDLE");
      }
    }
    const bool all_skipped = skipped_ == children_.size();
    resetChildren();
    index_ = 0;
    skipped_ = 0;
    return all_skipped ? NodeStatus::SKIPPED : NodeStatus::SUCCESS;
  }

  size_t index_ = 0, skipped_ = 0;
};

/// ReactiveSequence and ReactiveFallback: every tick starts from the first
/// child; a RUNNING child halts any other that was running.
template <NodeStatus kNext>
class Reactive : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }

 protected:
  static constexpr NodeStatus kEnd = kNext == NodeStatus::SUCCESS ? NodeStatus::FAILURE : NodeStatus::SUCCESS;
  NodeStatus tick() override {
    bool all_skipped = true;
    setStatus(NodeStatus::RUNNING);
    for (size_t i = 0; i < children_.size(); ++i) {
      const NodeStatus s = children_[i]->executeTick();
      all_skipped &= s == NodeStatus::SKIPPED;
      if (s == NodeStatus::RUNNING) {
        // Halt whatever else was running (an asynchronous child further on).
        for (size_t k = 0; k < children_.size(); ++k)
          if (k != i) haltChild(k);
        return s;
      }
      if (s == kEnd) {
        resetChildren();
        return s;
      }
      if (s == NodeStatus::SKIPPED) haltChild(i);
      if (s == NodeStatus::IDLE) throw LogicError("a child returned IDLE");
    }
    resetChildren();
    return all_skipped ? NodeStatus::SKIPPED : kNext;
  }
};
using ReactiveSequence = Reactive<NodeStatus::SUCCESS>;
using ReactiveFallback = Reactive<NodeStatus::FAILURE>;

class Parallel : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    return {
        InputPort<int>("success_count", "-1", "number of children that need to succeed to trigger a SUCCESS (-1: all)"),
        InputPort<int>("failure_count", "1", "number of children that need to fail to trigger a FAILURE")};
  }
  /// A count beyond the number of children can never be reached (BT.CPP
  /// throws when ticked; we say so when the tree loads).
  static std::string loadCheck(const NodeConfig& cfg, int children) {
    for (const char* port : {"success_count", "failure_count"}) {
      const auto c = literalPort<int>(cfg, port);
      if (!c) continue;
      const int need = *c < 0 ? children + *c + 1 : *c;
      if (need > children || need < 0)
        return std::string(port) + "=" + std::to_string(*c) + " cannot be reached with " +
               countOf(children, "child", "children");
    }
    return "";
  }
  void halt() override {
    clear();
    ControlNode::halt();
  }

 protected:
  NodeStatus tick() override {
    const int n = static_cast<int>(children_.size());
    const int sc = requireInput<int>("success_count"), fc = requireInput<int>("failure_count");
    const int need_success = sc < 0 ? std::max(n + sc + 1, 0) : sc;
    const int need_failure = fc < 0 ? std::max(n + fc + 1, 0) : fc;
    if (n < need_success) throw LogicError("Parallel: fewer children than success_count");
    if (n < need_failure) throw LogicError("Parallel: fewer children than failure_count");
    setStatus(NodeStatus::RUNNING);
    int skipped = 0;
    for (int i = 0; i < n; ++i) {
      if (!completed_.count(i)) {
        const NodeStatus s = children_[i]->executeTick();
        switch (s) {
          case NodeStatus::SKIPPED: ++skipped; break;
          case NodeStatus::SUCCESS:
            completed_.insert(i);
            ++successes_;
            break;
          case NodeStatus::FAILURE:
            completed_.insert(i);
            ++failures_;
            break;
          case NodeStatus::RUNNING: break;
          case NodeStatus::IDLE: throw LogicError("a child returned IDLE");
        }
      }
      if (successes_ >= need_success || (sc < 0 && successes_ + skipped >= need_success)) {
        clear();
        resetChildren();
        return NodeStatus::SUCCESS;
      }
      if (n - failures_ < need_success || failures_ == need_failure) {
        clear();
        resetChildren();
        return NodeStatus::FAILURE;
      }
    }
    return skipped == n ? NodeStatus::SKIPPED : NodeStatus::RUNNING;
  }

 private:
  void clear() {
    completed_.clear();
    successes_ = failures_ = 0;
  }
  std::set<int> completed_;
  int successes_ = 0, failures_ = 0;
};

class ParallelAll : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    return {InputPort<int>("max_failures", "1",
                           "if the number of children returning FAILURE reaches this value, ParallelAll returns "
                           "FAILURE (-1: all)")};
  }
  void halt() override {
    completed_.clear();
    failures_ = 0;
    ControlNode::halt();
  }

 protected:
  NodeStatus tick() override {
    const int n = static_cast<int>(children_.size());
    const int mf = requireInput<int>("max_failures");
    const int threshold = mf < 0 ? std::max(n + mf + 1, 0) : mf;
    if (n < threshold) throw LogicError("ParallelAll: fewer children than max_failures");
    setStatus(NodeStatus::RUNNING);
    int skipped = 0;
    for (int i = 0; i < n; ++i) {
      if (completed_.count(i)) continue;
      const NodeStatus s = children_[i]->executeTick();
      switch (s) {
        case NodeStatus::SKIPPED: ++skipped; break;
        case NodeStatus::SUCCESS: completed_.insert(i); break;
        case NodeStatus::FAILURE:
          completed_.insert(i);
          ++failures_;
          break;
        case NodeStatus::RUNNING: break;
        case NodeStatus::IDLE: throw LogicError("a child returned IDLE");
      }
    }
    if (skipped == n) return NodeStatus::SKIPPED;
    if (skipped + static_cast<int>(completed_.size()) >= n) {
      haltChildren();
      completed_.clear();
      const NodeStatus result = failures_ >= threshold ? NodeStatus::FAILURE : NodeStatus::SUCCESS;
      failures_ = 0;
      return result;
    }
    return NodeStatus::RUNNING;
  }

 private:
  std::set<int> completed_;
  int failures_ = 0;
};

class IfThenElse : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }
  void halt() override {
    index_ = 0;
    ControlNode::halt();
  }

 protected:
  NodeStatus tick() override {
    setStatus(NodeStatus::RUNNING);
    if (index_ == 0) {
      const NodeStatus c = children_[0]->executeTick();
      if (c == NodeStatus::RUNNING) return c;
      if (c == NodeStatus::SUCCESS) {
        index_ = 1;
      } else if (c == NodeStatus::FAILURE) {
        if (children_.size() == 3) {
          index_ = 2;
        } else {
          resetChildren();
          return c;
        }
      } else if (c == NodeStatus::SKIPPED) {
        return c;
      }
    }
    const NodeStatus s = children_[index_]->executeTick();
    if (s == NodeStatus::RUNNING) return s;
    resetChildren();
    index_ = 0;
    return s;
  }

  size_t index_ = 0;
};

class WhileDoElse : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    setStatus(NodeStatus::RUNNING);
    const NodeStatus c = children_[0]->executeTick();
    if (c == NodeStatus::RUNNING) return c;
    if (c == NodeStatus::SKIPPED) return c;
    NodeStatus s = NodeStatus::IDLE;
    if (c == NodeStatus::SUCCESS) {
      if (children_.size() == 3) haltChild(2);
      s = children_[1]->executeTick();
    } else {
      if (children_.size() == 3) {
        haltChild(1);
        s = children_[2]->executeTick();
      } else {
        s = NodeStatus::FAILURE;
      }
    }
    if (s == NodeStatus::RUNNING) return s;
    resetChildren();
    return s;
  }
};

/// Equality as BT.CPP's Switch compares: the same string, the same enum, or
/// the same number.
bool switchEqual(const std::string& a, const std::string& b, const ScriptingEnums& enums) {
  if (a == b) return true;
  auto number = [&](const std::string& s, double* out) {
    auto e = enums.find(s);
    if (e != enums.end()) {
      *out = static_cast<double>(e->second);
      return true;
    }
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return !s.empty() && *end == '\0';
  };
  double x, y;
  return number(a, &x) && number(b, &y) && x == y;
}

template <int N>
class Switch : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    PortsList p{InputPort<std::string>("variable")};
    for (int i = 1; i <= N; ++i) p.insert(InputPort<std::string>("case_" + std::to_string(i)));
    return p;
  }
  void halt() override {
    running_ = -1;
    ControlNode::halt();
  }

 protected:
  NodeStatus tick() override {
    int match = N;  // default
    std::string variable;
    if (auto v = getInput<std::string>("variable")) {
      variable = *v;
      for (int i = 0; i < N; ++i) {
        auto c = getInput<std::string>("case_" + std::to_string(i + 1));
        if (c && switchEqual(variable, *c, config().context->enums)) {
          match = i;
          break;
        }
      }
    }
    if (running_ != -1 && running_ != match) haltChild(running_);
    const NodeStatus s = children_[match]->executeTick();
    if (s == NodeStatus::SKIPPED) {
      running_ = -1;
    } else if (s == NodeStatus::RUNNING) {
      running_ = match;
    } else {
      resetChildren();
      running_ = -1;
    }
    return s;
  }

  int running_ = -1;
};

}  // namespace

void registerControlNodes(BehaviorTreeFactory& f) {
  registerControl<Sequence>(f, "Sequence", 1, -1);
  registerControl<SequenceWithMemory>(f, "SequenceWithMemory", 1, -1);
  registerControl<ReactiveSequence>(f, "ReactiveSequence", 1, -1);
  registerControl<Fallback>(f, "Fallback", 1, -1);
  registerControl<ReactiveFallback>(f, "ReactiveFallback", 1, -1);
  registerControl<Parallel>(f, "Parallel", 1, -1);
  registerControl<ParallelAll>(f, "ParallelAll", 1, -1);
  registerControl<IfThenElse>(f, "IfThenElse", 2, 3);
  registerControl<WhileDoElse>(f, "WhileDoElse", 2, 3);
  registerControl<Switch<2>>(f, "Switch2", 3, 3);
  registerControl<Switch<3>>(f, "Switch3", 4, 4);
  registerControl<Switch<4>>(f, "Switch4", 5, 5);
  registerControl<Switch<5>>(f, "Switch5", 6, 6);
  registerControl<Switch<6>>(f, "Switch6", 7, 7);
}

}  // namespace trolleybot::bt::builtin
