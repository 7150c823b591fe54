// The built-in nodes of BehaviorTree.CPP v4 (controls, decorators, actions)
// and the four Nav2 nodes mission trees need, with the same IDs, port names,
// defaults and semantics. Time comes from the tree's injected clock.

#include <cmath>
#include <set>

#include "bt/factory.h"

namespace trolleybot::bt {

namespace {

/// A script given literally on a port, parsed once when the node is built (a
/// syntax error is then a load error); nullopt when the port names a
/// blackboard entry, read at tick time.
std::optional<Script> literalScript(const NodeConfig& cfg, const std::string& port) {
  auto it = cfg.ports.find(port);
  if (it == cfg.ports.end() || blackboardKey(it->second, port)) return std::nullopt;
  return Script::parse(it->second);
}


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
    return {InputPort<int>("success_count", "-1",
                           "number of children that need to succeed to trigger a SUCCESS (-1: all)"),
            InputPort<int>("failure_count", "1", "number of children that need to fail to trigger a FAILURE")};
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

// Nav2 controls.

class RecoveryNode : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() {
    return {InputPort<int>("number_of_retries", "1", "number of retries")};
  }
  void halt() override {
    ControlNode::halt();
    retries_ = 0;
    index_ = 0;
  }

 protected:
  NodeStatus tick() override {
    const int max_retries = requireInput<int>("number_of_retries");
    setStatus(NodeStatus::RUNNING);
    while (index_ < children_.size() && retries_ <= max_retries) {
      const NodeStatus s = children_[index_]->executeTick();
      if (index_ == 0) {
        switch (s) {
          case NodeStatus::SKIPPED: halt(); return s;
          case NodeStatus::SUCCESS: halt(); return s;
          case NodeStatus::RUNNING: return s;
          case NodeStatus::FAILURE:
            if (retries_ < max_retries) {
              haltChild(0);
              ++index_;
              break;
            }
            halt();
            return s;
          default: throw LogicError("a child returned IDLE");
        }
      } else {
        switch (s) {
          case NodeStatus::SKIPPED:
            // No recovery possible: fail, without counting a retry.
            index_ = 0;
            haltChild(1);
            return NodeStatus::FAILURE;
          case NodeStatus::RUNNING: return s;
          case NodeStatus::SUCCESS:
            haltChild(1);
            ++retries_;
            index_ = 0;
            break;
          case NodeStatus::FAILURE: halt(); return s;
          default: throw LogicError("a child returned IDLE");
        }
      }
    }
    halt();
    return NodeStatus::FAILURE;
  }

  int retries_ = 0;
  size_t index_ = 0;
};

class PipelineSequence : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }
  void halt() override {
    ControlNode::halt();
    last_ = 0;
  }

 protected:
  NodeStatus tick() override {
    for (size_t i = 0; i < children_.size(); ++i) {
      const NodeStatus s = children_[i]->executeTick();
      switch (s) {
        case NodeStatus::FAILURE:
          haltChildren();
          last_ = 0;
          return s;
        case NodeStatus::SUCCESS: break;
        case NodeStatus::SKIPPED: break;
        case NodeStatus::RUNNING:
          if (i >= last_) {
            last_ = i;
            return s;
          }
          break;
        default: throw LogicError("a child returned IDLE");
      }
    }
    haltChildren();
    last_ = 0;
    return NodeStatus::SUCCESS;
  }

  size_t last_ = 0;
};

class RoundRobin : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {}; }
  void halt() override {
    ControlNode::halt();
    index_ = 0;
    failed_ = 0;
  }

 protected:
  NodeStatus tick() override {
    const size_t n = children_.size();
    setStatus(NodeStatus::RUNNING);
    size_t skipped = 0;
    while (failed_ + skipped < n) {
      const NodeStatus s = children_[index_]->executeTick();
      if (s != NodeStatus::RUNNING && ++index_ == n) index_ = 0;
      switch (s) {
        case NodeStatus::SUCCESS:
          failed_ = 0;
          haltChildren();
          return s;
        case NodeStatus::FAILURE: ++failed_; break;
        case NodeStatus::SKIPPED: ++skipped; break;
        case NodeStatus::RUNNING: return s;
        default: throw LogicError("a child returned IDLE");
      }
    }
    const bool all_skipped = skipped == n;
    halt();
    return all_skipped ? NodeStatus::SKIPPED : NodeStatus::FAILURE;
  }

  size_t index_ = 0, failed_ = 0;
};

// -------------------------------------------------------------- decorators

class Inverter : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    setStatus(NodeStatus::RUNNING);
    const NodeStatus s = child_->executeTick();
    switch (s) {
      case NodeStatus::SUCCESS: resetChild(); return NodeStatus::FAILURE;
      case NodeStatus::FAILURE: resetChild(); return NodeStatus::SUCCESS;
      default: return s;
    }
  }
};

template <NodeStatus kResult>
class Force : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    setStatus(NodeStatus::RUNNING);
    const NodeStatus s = child_->executeTick();
    if (isStatusCompleted(s)) {
      resetChild();
      return kResult;
    }
    return s;
  }
};

class Repeat : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<int>("num_cycles", "Repeat a successful child up to N times. Use -1 to create an infinite loop.")};
  }
  void halt() override {
    count_ = 0;
    DecoratorNode::halt();
  }

 protected:
  NodeStatus tick() override {
    const int n = requireInput<int>("num_cycles");
    bool loop = count_ < n || n == -1;
    setStatus(NodeStatus::RUNNING);
    while (loop) {
      const NodeStatus prev = child_->status();
      const NodeStatus s = child_->executeTick();
      switch (s) {
        case NodeStatus::SUCCESS:
          ++count_;
          loop = count_ < n || n == -1;
          resetChild();
          // As BT.CPP: a child that completed within one tick hands the flow
          // back (RUNNING + wake-up), so that the loop stays interruptible.
          if (prev == NodeStatus::IDLE && loop) {
            emitWakeUpSignal();
            return NodeStatus::RUNNING;
          }
          break;
        case NodeStatus::FAILURE:
          count_ = 0;
          resetChild();
          return s;
        case NodeStatus::RUNNING: return s;
        case NodeStatus::SKIPPED:
          resetChild();  // the counter is kept
          return s;
        default: throw LogicError("a child returned IDLE");
      }
    }
    count_ = 0;
    return NodeStatus::SUCCESS;
  }

  int count_ = 0;
};

class RetryUntilSuccessful : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<int>("num_attempts",
                           "Execute again a failing child up to N times. Use -1 to create an infinite loop.")};
  }
  void halt() override {
    tries_ = 0;
    DecoratorNode::halt();
  }

 protected:
  NodeStatus tick() override {
    const int n = requireInput<int>("num_attempts");
    bool loop = tries_ < n || n == -1;
    if (status() == NodeStatus::IDLE) all_skipped_ = true;
    setStatus(NodeStatus::RUNNING);
    while (loop) {
      const NodeStatus prev = child_->status();
      const NodeStatus s = child_->executeTick();
      all_skipped_ &= s == NodeStatus::SKIPPED;
      switch (s) {
        case NodeStatus::SUCCESS:
          tries_ = 0;
          resetChild();
          return s;
        case NodeStatus::FAILURE:
          ++tries_;
          loop = tries_ < n || n == -1;
          resetChild();
          if (prev == NodeStatus::IDLE && loop) {
            emitWakeUpSignal();
            return NodeStatus::RUNNING;
          }
          break;
        case NodeStatus::RUNNING: return s;
        case NodeStatus::SKIPPED: return s;
        default: throw LogicError("a child returned IDLE");
      }
    }
    tries_ = 0;
    return all_skipped_ ? NodeStatus::SKIPPED : NodeStatus::FAILURE;
  }

  int tries_ = 0;
  bool all_skipped_ = true;
};

class KeepRunningUntilFailure : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {}; }

 protected:
  NodeStatus tick() override {
    setStatus(NodeStatus::RUNNING);
    const NodeStatus s = child_->executeTick();
    switch (s) {
      case NodeStatus::SUCCESS: resetChild(); return NodeStatus::RUNNING;
      case NodeStatus::FAILURE: resetChild(); return s;
      default: return s;
    }
  }
};

/// A decorator timing its child from the first tick after it was idle
/// (Timeout, Delay); halting it or stopTimer() starts the next run afresh.
class TimedDecorator : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  void halt() override {
    started_ = false;
    DecoratorNode::halt();
  }

 protected:
  /// Seconds since this run's first tick (0 on it, which also reports RUNNING).
  double elapsed() {
    if (!started_) {
      started_ = true;
      start_ = now();
      setStatus(NodeStatus::RUNNING);
    }
    return now() - start_;
  }
  void stopTimer() { started_ = false; }

 private:
  bool started_ = false;
  double start_ = 0.0;
};

class Timeout : public TimedDecorator {
 public:
  using TimedDecorator::TimedDecorator;
  static PortsList providedPorts() {
    return {InputPort<unsigned>("msec", "After a certain amount of time, halt() the child if it is still running.")};
  }

 protected:
  NodeStatus tick() override {
    const double limit = requireInput<unsigned>("msec") / 1000.0;
    if (elapsed() >= limit && limit > 0.0) {
      resetChild();
      stopTimer();
      return NodeStatus::FAILURE;
    }
    const NodeStatus s = child_->executeTick();
    if (isStatusCompleted(s) || s == NodeStatus::SKIPPED) {
      stopTimer();
      if (isStatusCompleted(s)) resetChild();
    }
    return s;
  }
};

class Delay : public TimedDecorator {
 public:
  using TimedDecorator::TimedDecorator;
  static PortsList providedPorts() {
    return {InputPort<unsigned>("delay_msec", "Tick the child after a few milliseconds")};
  }

 protected:
  NodeStatus tick() override {
    const double delay = requireInput<unsigned>("delay_msec") / 1000.0;
    if (elapsed() < delay) return NodeStatus::RUNNING;
    const NodeStatus s = child_->executeTick();
    if (isStatusCompleted(s)) {
      stopTimer();
      resetChild();
    }
    return s;
  }
};

class RunOnce : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    return {InputPort<bool>("then_skip", "true",
                            "If true, skip after the first execution, otherwise return the same NodeStatus returned "
                            "once by the child.")};
  }

 protected:
  NodeStatus tick() override {
    const bool skip = requireInput<bool>("then_skip");
    if (done_) return skip ? NodeStatus::SKIPPED : result_;
    setStatus(NodeStatus::RUNNING);
    const NodeStatus s = child_->executeTick();
    if (isStatusCompleted(s)) {
      done_ = true;
      result_ = s;
      resetChild();
    }
    return s;
  }

  bool done_ = false;
  NodeStatus result_ = NodeStatus::SUCCESS;
};

class Precondition : public DecoratorNode {
 public:
  Precondition(const std::string& name, const NodeConfig& cfg) : DecoratorNode(name, cfg) {
    // Parsed once; a syntax error is a load error (checked by the factory too).
    script_ = literalScript(cfg, "if");
  }
  static PortsList providedPorts() {
    return {InputPort<std::string>("if"), InputPort<NodeStatus>("else", "FAILURE",
                                                                "Return status if condition is false")};
  }

 protected:
  NodeStatus tick() override {
    const NodeStatus else_status = requireInput<NodeStatus>("else");
    if (!script_) script_ = Script::parse(requireInput<std::string>("if"));
    if (child_->status() == NodeStatus::RUNNING ||
        script_->evaluate(*config().blackboard, &config().context->enums).truthy()) {
      setStatus(NodeStatus::RUNNING);
      const NodeStatus s = child_->executeTick();
      if (isStatusCompleted(s)) resetChild();
      return s;
    }
    return else_status;
  }

 private:
  std::optional<Script> script_;
};

class RateController : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {InputPort<double>("hz", "10.0", "Rate")}; }

 protected:
  NodeStatus tick() override {
    const double hz = requireInput<double>("hz");
    if (!(hz > 0.0)) throw RuntimeError("RateController: hz must be positive");
    if (status() == NodeStatus::IDLE) {
      start_ = now();
      first_ = true;
    }
    setStatus(NodeStatus::RUNNING);
    if (first_ || child_->status() == NodeStatus::RUNNING || now() - start_ >= 1.0 / hz) {
      first_ = false;
      const NodeStatus s = child_->executeTick();
      switch (s) {
        case NodeStatus::RUNNING: return s;
        case NodeStatus::SUCCESS: start_ = now(); return s;
        default: return NodeStatus::FAILURE;
      }
    }
    return status();
  }

  double start_ = 0.0;
  bool first_ = true;
};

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
  static PortsList providedPorts() { return {InputPort<std::string>("code", "Piece of code that can be parsed")}; }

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
    return {InputPort<std::string>("code", "Piece of code that can be parsed. Must return false or true")};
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
            BidirectionalPort("output_key", "Name of the blackboard entry where the value should be written")};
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

template <typename T>
void control(BehaviorTreeFactory& f, const std::string& id, int min_children, int max_children,
             const std::string& description = "") {
  NodeManifest m{id, NodeType::CONTROL, T::providedPorts(), description, min_children, max_children};
  f.registerBuilder(m, [](const std::string& name, const NodeConfig& cfg) { return std::unique_ptr<TreeNode>(new T(name, cfg)); });
}

}  // namespace

void registerBuiltinNodes(BehaviorTreeFactory& f) {
  control<Sequence>(f, "Sequence", 1, -1);
  control<SequenceWithMemory>(f, "SequenceWithMemory", 1, -1);
  control<ReactiveSequence>(f, "ReactiveSequence", 1, -1);
  control<Fallback>(f, "Fallback", 1, -1);
  control<ReactiveFallback>(f, "ReactiveFallback", 1, -1);
  control<Parallel>(f, "Parallel", 1, -1);
  control<ParallelAll>(f, "ParallelAll", 1, -1);
  control<IfThenElse>(f, "IfThenElse", 2, 3);
  control<WhileDoElse>(f, "WhileDoElse", 2, 3);
  control<Switch<2>>(f, "Switch2", 3, 3);
  control<Switch<3>>(f, "Switch3", 4, 4);
  control<Switch<4>>(f, "Switch4", 5, 5);
  control<Switch<5>>(f, "Switch5", 6, 6);
  control<Switch<6>>(f, "Switch6", 7, 7);
  control<RecoveryNode>(f, "RecoveryNode", 2, 2, "Nav2: retry the first child after the second (recovery) succeeds");
  control<PipelineSequence>(f, "PipelineSequence", 1, -1, "Nav2: re-ticks earlier children while a later one runs");
  control<RoundRobin>(f, "RoundRobin", 1, -1, "Nav2: ticks the children in turn until one succeeds");
  f.registerNodeType<Inverter>("Inverter");
  f.registerNodeType<Force<NodeStatus::SUCCESS>>("ForceSuccess");
  f.registerNodeType<Force<NodeStatus::FAILURE>>("ForceFailure");
  f.registerNodeType<Repeat>("Repeat");
  f.registerNodeType<RetryUntilSuccessful>("RetryUntilSuccessful");
  f.registerNodeType<KeepRunningUntilFailure>("KeepRunningUntilFailure");
  f.registerNodeType<Timeout>("Timeout");
  f.registerNodeType<Delay>("Delay");
  f.registerNodeType<RunOnce>("RunOnce");
  f.registerNodeType<Precondition>("Precondition");
  f.registerNodeType<RateController>("RateController", "Nav2: ticks the child at most at the given rate");
  f.registerNodeType<Always<NodeStatus::SUCCESS>>("AlwaysSuccess");
  f.registerNodeType<Always<NodeStatus::FAILURE>>("AlwaysFailure");
  f.registerNodeType<ScriptNode>("Script");
  f.registerNodeType<ScriptCondition>("ScriptCondition");
  f.registerNodeType<SetBlackboard>("SetBlackboard");
  f.registerNodeType<Sleep>("Sleep");
}

}  // namespace trolleybot::bt
