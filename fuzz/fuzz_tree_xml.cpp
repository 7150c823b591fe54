// libFuzzer target: the behaviour-tree XML loader (BehaviorTree.CPP v4
// format) against the mission's palette, with its port, remap, subtree and
// data-flow checks and the scripts in its ports: a tree loads or is refused
// with a TreeLoadError or an InputError.
#include <cstdint>
#include <memory>
#include <string>

#include "bt/factory.h"
#include "common/errors.h"
#include "nodes/mission_nodes.h"

namespace {
trolleybot::bt::BehaviorTreeFactory& factory() {
  static auto* f = [] {
    auto* made = new trolleybot::bt::BehaviorTreeFactory();
    trolleybot::nodes::registerMissionNodes(*made, nullptr);
    return made;
  }();
  return *f;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    auto inputs = trolleybot::nodes::missionBlackboard(trolleybot::nodes::MissionInputs{});
    trolleybot::bt::Tree tree = factory().createTreeFromText(xml, "", inputs);
  } catch (const trolleybot::bt::TreeLoadError&) {
  } catch (const trolleybot::InputError&) {
  }
  return 0;
}
