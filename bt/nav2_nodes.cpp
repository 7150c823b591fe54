// The four Nav2 nodes mission trees need (RecoveryNode, PipelineSequence,
// RoundRobin, RateController), with Nav2's IDs, ports and semantics.

#include <cmath>
#include <set>

#include "bt/builtin_nodes.h"

namespace trolleybot::bt::builtin {

namespace {

class RecoveryNode : public ControlNode {
 public:
  using ControlNode::ControlNode;
  static PortsList providedPorts() { return {InputPort<int>("number_of_retries", "1", "number of retries")}; }
  static std::string loadCheck(const NodeConfig& cfg, int) {
    const auto n = literalPort<int>(cfg, "number_of_retries");
    if (n && *n < 0) return "number_of_retries must be at least 0, got " + std::to_string(*n);
    return "";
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

class RateController : public DecoratorNode {
 public:
  using DecoratorNode::DecoratorNode;
  static PortsList providedPorts() { return {InputPort<double>("hz", "10.0", "Rate")}; }
  static std::string loadCheck(const NodeConfig& cfg, int) {
    const auto hz = literalPort<double>(cfg, "hz");
    if (hz && !(*hz > 0.0 && std::isfinite(*hz))) return "hz must be a positive rate, got " + cfg.ports.at("hz");
    return "";
  }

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

}  // namespace

void registerNav2Nodes(BehaviorTreeFactory& f) {
  registerControl<RecoveryNode>(f, "RecoveryNode", 2, 2,
                                "Nav2: retry the first child after the second (recovery) succeeds");
  registerControl<PipelineSequence>(f, "PipelineSequence", 1, -1,
                                    "Nav2: re-ticks earlier children while a later one runs");
  registerControl<RoundRobin>(f, "RoundRobin", 1, -1, "Nav2: ticks the children in turn until one succeeds");
  f.registerNodeType<RateController>("RateController", "Nav2: ticks the child at most at the given rate");
}

}  // namespace trolleybot::bt::builtin
