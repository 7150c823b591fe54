// GiveUpTarget: the selection skips the target from now on (TargetMemory):
// a frontier or a proposal the tree decided not to pursue, with the reason
// in the events.

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;

class GiveUpTarget : public bt::SyncActionNode, WithContext {
 public:
  GiveUpTarget(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : SyncActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    return {bt::InputPort<skills::Target>("target", "{target}", "a frontier or proposal target"),
            bt::InputPort<bool>("retry_later", "true",
                                "a frontier may come back once when nothing else is left (selection.frontier_retries)"),
            bt::InputPort<std::string>("reason", "given up by the tree", "for the events")};
  }
  NodeStatus tick() override {
    NodeServices& c = ctx(*this);
    const skills::Target t = targetInput(*this);
    switch (t.kind) {
      case skills::TargetKind::kFrontier: c.memory.giveUpFrontier(t.point, requireInput<bool>("retry_later")); break;
      case skills::TargetKind::kProposal: c.memory.giveUpProposal(t.point); break;
      default:
        throw bt::RuntimeError(std::string("target is a ") + skills::toString(t.kind) +
                               ": a trolley is given up with MarkTrolleyFailed");
    }
    c.log(describe(t) + ": " + requireInput<std::string>("reason") + ", not selected again");
    return NodeStatus::SUCCESS;
  }
};

}  // namespace

void registerGiveUpTarget(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<GiveUpTarget>(f, "GiveUpTarget", bt::NodeType::ACTION,
                        "the selection skips this frontier or proposal from now on", c);
}

}  // namespace trolleybot::nodes
