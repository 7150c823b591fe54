#pragma once
/// The mission's BT leaves (trees/trolleybot_nodes.xml is their palette):
/// thin nodes that bind the skills to ports. Long-running ones are stateful
/// and stop the robot when halted.
///
///   SelectNextTarget   target (out), target_kind (out)   TSP-PC target selection; FAILURE when nothing is left
///   IsTargetKind       target_kind, kind                  SUCCESS when they match
///   TrolleyInView                                         a confirmed trolley not yet collected is in view
///   NavigateTo         target                             drive to the target's goal (frontier: until explored)
///   InspectProposal    target                             drive to the viewpoint and look
///   TrolleyConfirmed   target                             the proposal or trolley target is a trolley
///   ApproachTrolley    target                             pre-grasp pose, then the straight final approach
///   Grasp                                                 take the handle
///   ReturnToDock                                          carry the trolley to the dock
///   Release                                               let go of it
///   BackUp             distance                           reverse in a straight line
///   MarkTrolleyFailed  target                             give up on the trolley (and drop it if held)
///   ExplorationComplete                                   no frontier, proposal or confirmed trolley left

#include "bt/factory.h"
#include "nodes/mission_context.h"

namespace trolleybot::nodes {

/// Registers every mission node. `context` may be null for loading and
/// checking trees (bt check, bt models); ticking a node then throws.
void registerMissionNodes(bt::BehaviorTreeFactory& factory, MissionContext* context);

}  // namespace trolleybot::nodes
