// The decorator nodes of BehaviorTree.CPP v4, with its IDs, ports and semantics.
// Time comes from the tree's injected clock.

#include <cmath>
#include <set>

#include "bt/builtin_nodes.h"

namespace trolleybot::bt::builtin {

namespace {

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

/// Repeat (ticks a child that succeeds again, up to num_cycles times) and
/// RetryUntilSuccessful (ticks a child that fails again, up to num_attempts
/// times): one loop with the roles of SUCCESS and FAILURE swapped.
template <NodeStatus kAgain>
class Looping : public DecoratorNode {
  static constexpr bool kRetry = kAgain == NodeStatus::FAILURE;
  static constexpr NodeStatus kStop = kRetry ? NodeStatus::SUCCESS : NodeStatus::FAILURE;
  static const char* portName() { return kRetry ? "num_attempts" : "num_cycles"; }

 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() {
    if constexpr (kRetry)
      return {InputPort<int>("num_attempts",
                             "Execute again a failing child up to N times. Use -1 to create an infinite loop.")};
    else
      return {
          InputPort<int>("num_cycles", "Repeat a successful child up to N times. Use -1 to create an infinite loop.")};
  }
  static std::string loadCheck(const NodeConfig& cfg, int) {
    const auto n = literalPort<int>(cfg, portName());
    if (n && *n < -1) return std::string(portName()) + " must be -1 (forever) or at least 0, got " + std::to_string(*n);
    return "";
  }
  void halt() override {
    count_ = 0;
    DecoratorNode::halt();
  }

 protected:
  NodeStatus tick() override {
    const int n = requireInput<int>(portName());
    bool loop = count_ < n || n == -1;
    if (status() == NodeStatus::IDLE) all_skipped_ = true;
    setStatus(NodeStatus::RUNNING);
    while (loop) {
      const NodeStatus prev = child_->status();
      const NodeStatus s = child_->executeTick();
      all_skipped_ &= s == NodeStatus::SKIPPED;
      if (s == kAgain) {
        ++count_;
        loop = count_ < n || n == -1;
        resetChild();
        // As BT.CPP: a child that completed within one tick hands the flow
        // back (RUNNING + wake-up), so that the loop stays interruptible.
        if (prev == NodeStatus::IDLE && loop) {
          emitWakeUpSignal();
          return NodeStatus::RUNNING;
        }
      } else if (s == kStop) {
        count_ = 0;
        resetChild();
        return s;
      } else if (s == NodeStatus::RUNNING) {
        return s;
      } else if (s == NodeStatus::SKIPPED) {
        if (!kRetry) resetChild();  // the counter is kept
        return s;
      } else {
        throw LogicError("a child returned IDLE");
      }
    }
    count_ = 0;
    if constexpr (kRetry) return all_skipped_ ? NodeStatus::SKIPPED : NodeStatus::FAILURE;
    return NodeStatus::SUCCESS;
  }

 private:
  int count_ = 0;
  bool all_skipped_ = true;
};
using Repeat = Looping<NodeStatus::SUCCESS>;
using RetryUntilSuccessful = Looping<NodeStatus::FAILURE>;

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
    return {scriptPort(InputPort<std::string>("if")),
            InputPort<NodeStatus>("else", "FAILURE", "Return status if condition is false")};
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

}  // namespace

void registerDecoratorNodes(BehaviorTreeFactory& f) {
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
}

}  // namespace trolleybot::bt::builtin
