#pragma once
/// The mission's BT nodes (trees/trolleybot_nodes.xml is their palette; each
/// node in its own file under nodes/actions/ and nodes/conditions/; ports,
/// error codes and the shipped trees in docs/trees.md): thin nodes that bind
/// the skills to ports. Long-running ones are stateful and stop what they
/// started when halted; failing ones write error_code / error_msg.
///
/// Actions:    SelectNextTarget, NavigateTo, NavigateToPose, ComputePathToPose, ComputeViewpoint,
///             FollowPath, InspectProposal, ApproachTrolley, Grasp, Release,
///             ReturnToDock, BackUp, MarkTrolleyFailed, GiveUpTarget, LogEvent
/// Conditions: IsTargetKind, TrolleyInView, TrolleyConfirmed, IsHolding,
///             TargetExplored, ExplorationComplete, IsStuck, MissionTimeElapsed

#include "bt/blackboard.h"
#include "bt/factory.h"
#include "nodes/mission_context.h"

namespace trolleybot::nodes {

/// Registers every mission node. `context` may be null for loading and
/// checking trees (bt check, bt models); ticking a node then throws.
void registerMissionNodes(bt::BehaviorTreeFactory& factory, MissionContext* context);

/// The root blackboard a mission tree is loaded with: the mission's declared
/// inputs, which a tree may read without writing them first — {dock} (the
/// dock pose, for NavigateToPose).
bt::Blackboard::Ptr missionBlackboard(const MissionInputs& inputs);

}  // namespace trolleybot::nodes
