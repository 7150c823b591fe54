// BackUp: reverse in a straight line, as far as the footprint stays clear
// behind (up to `distance`). DriveOnHeading (Nav2's behaviour of that
// name): the same forwards. A robot wedged with its back against a door
// jamb has no room behind and plans nothing from where it stands (its
// footprint 2 cm into the jamb's cell); ahead there is room (office seed
// 10, stop 51: stuck 180 s in a doorway, BackUp failing every time).

#include <cmath>

#include "bt/builtin_nodes.h"
#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::Navigator;

/// `kSign` -1: BackUp, +1: DriveOnHeading.
template <int kSign>
class StraightMove : public Driving {
 public:
  using Driving::Driving;
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("no_room | following_failed");
    p.insert(bt::InputPort<double>("distance", "1.0", kSign < 0 ? "[m] how far to reverse" : "[m] how far to drive"));
    p.insert(bt::InputPort<double>(
        "clearance", "0.05",
        kSign < 0 ? "[m] kept behind the body while reversing" : "[m] kept ahead of the body while driving"));
    return p;
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    const auto d = bt::builtin::literalPort<double>(cfg, "distance");
    if (d && !(*d >= 0.0 && *d <= 10.0)) return "distance must be in [0, 10] m, got " + cfg.ports.at("distance");
    const auto k = bt::builtin::literalPort<double>(cfg, "clearance");
    if (k && !(*k >= 0.0 && *k <= 1.0)) return "clearance must be in [0, 1] m, got " + cfg.ports.at("clearance");
    return "";
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    clearError(*this);
    const double d = requireInput<double>("distance");
    const double keep = requireInput<double>("clearance");
    if (!(d > 0.0)) return NodeStatus::SUCCESS;
    const Pose2& r = c.state.pose;
    double ok = 0.0;
    for (double s = 0.1; s <= d + 1e-9; s += 0.1) {
      const Pose2 p{r.x + kSign * s * std::cos(r.yaw), r.y + kSign * s * std::sin(r.yaw), r.yaw};
      if (c.navigator.bodyClearance(c.mapper.map(), p, c.holding()) < keep) break;
      ok = s;
    }
    if (ok < 0.1) {
      const char* why = kSign < 0 ? "no room behind the robot" : "no room ahead of the robot";
      setError(*this, "no_room", why);
      c.log(std::string(kSign < 0 ? "back-up: " : "drive on heading: ") + why);
      return NodeStatus::FAILURE;
    }
    straight(kSign * ok, c.holding());
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    switch (navStatus()) {
      case Navigator::Status::kPlanning:
      case Navigator::Status::kFollowing: return NodeStatus::RUNNING;
      case Navigator::Status::kReached: started_ = false; return NodeStatus::SUCCESS;
      default:
        started_ = false;
        setError(*this, "following_failed", ctx(*this).navigator.reason());
        return NodeStatus::FAILURE;
    }
  }
};

}  // namespace

void registerBackUp(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<StraightMove<-1>>(f, "BackUp", bt::NodeType::ACTION, "reverse in a straight line, as far as there is room",
                            c);
  addNode<StraightMove<+1>>(f, "DriveOnHeading", bt::NodeType::ACTION,
                            "drive forwards in a straight line, as far as there is room", c);
}

}  // namespace trolleybot::nodes
