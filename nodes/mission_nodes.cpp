#include "nodes/mission_nodes.h"

#include <cmath>
#include <cstdio>

#include "nodes/node_support.h"

namespace trolleybot::nodes {

namespace {

/// "x;y;yaw" [m, m, rad] (BT.CPP's convention for composite port values).
Pose2 poseFromText(const std::string& s) {
  double v[3];
  char tail = 0;
  if (std::sscanf(s.c_str(), "%lf;%lf;%lf%c", &v[0], &v[1], &v[2], &tail) != 3 || !std::isfinite(v[0]) ||
      !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw bt::RuntimeError("a pose is \"x;y;yaw\" (metres, metres, radians), got '" + s + "'");
  return {v[0], v[1], v[2]};
}

std::string poseToText(const Pose2& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3f;%.3f;%.3f", p.x, p.y, p.yaw);
  return buf;
}

}  // namespace

void registerMissionNodes(bt::BehaviorTreeFactory& f, MissionContext* c) {
  bt::registerConverter<skills::Target>(
      "trolleybot::skills::Target",
      [](const std::string& s) -> skills::Target {
        throw bt::RuntimeError("a target cannot be written in XML ('" + s +
                               "'); it comes from SelectNextTarget (NavigateToPose takes a pose)");
      },
      [](const skills::Target& t) { return describe(t); });
  bt::registerConverter<Pose2>("trolleybot::Pose2", poseFromText, poseToText);
  bt::registerConverter<skills::PlannedPath>(
      "trolleybot::skills::PlannedPath",
      [](const std::string& s) -> skills::PlannedPath {
        throw bt::RuntimeError("a path cannot be written in XML ('" + s + "'); it comes from ComputePathToPose");
      },
      [](const skills::PlannedPath& p) {
        return "path " + std::to_string(p.id) + " of " + std::to_string(p.poses.size()) + " poses";
      });
  // One set of services shared by the nodes built (none when loading only to check).
  const ServicesPtr services = c ? std::make_shared<NodeServices>(*c) : nullptr;
  for (auto reg : {registerSelectNextTarget,
                   registerNavigateTo,
                   registerNavigateToPose,
                   registerInspectProposal,
                   registerApproachTrolley,
                   registerGrasp,
                   registerRelease,
                   registerReturnToDock,
                   registerBackUp,
                   registerMarkTrolleyFailed,
                   registerLogEvent,
                   registerClearMapAround,
                   registerIsTargetKind,
                   registerTrolleyInView,
                   registerTrolleyConfirmed,
                   registerIsHolding,
                   registerTrolleySlipped,
                   registerTrolleyGone,
                   registerExplorationComplete,
                   registerIsStuck,
                   registerMissionTimeElapsed,
                   registerComputePathToPose,
                   registerFollowPath,
                   registerTargetExplored,
                   registerGiveUpTarget,
                   registerComputeViewpoint,
                   registerSelectSearchViewpoint})
    reg(f, services);
}

bt::Blackboard::Ptr missionBlackboard(const MissionInputs& inputs) {
  bt::Blackboard::Ptr bb = bt::Blackboard::create();
  bb->set("dock", bt::Any(inputs.dock));
  return bb;
}

}  // namespace trolleybot::nodes
