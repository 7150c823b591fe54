# The mission's BT nodes (one per file), their context and the executive:
# skills bound to the BT engine and to the robot interface (DESIGN.md:
# apps -> nodes -> skills, bt, hw).
add_library(trolleybot_nodes
  mission_context.cpp
  mission_nodes.cpp
  node_support.cpp
  executive.cpp
  journal.cpp
  localizer.cpp
  safety_check.cpp
  safety_guard.cpp
  actions/approach_trolley.cpp
  actions/back_up.cpp
  actions/clear_map_around.cpp
  actions/compute_path_to_pose.cpp
  actions/compute_viewpoint.cpp
  actions/follow_path.cpp
  actions/give_up_target.cpp
  actions/grasp.cpp
  actions/inspect_proposal.cpp
  actions/log_event.cpp
  actions/mark_trolley_failed.cpp
  actions/navigate_to.cpp
  actions/navigate_to_pose.cpp
  actions/release.cpp
  actions/return_to_dock.cpp
  actions/select_next_target.cpp
  actions/select_search_viewpoint.cpp
  conditions/exploration_complete.cpp
  conditions/is_holding.cpp
  conditions/trolley_gone.cpp
  conditions/trolley_slipped.cpp
  conditions/is_stuck.cpp
  conditions/is_target_kind.cpp
  conditions/mission_time_elapsed.cpp
  conditions/target_explored.cpp
  conditions/trolley_confirmed.cpp
  conditions/trolley_in_view.cpp)
target_link_libraries(trolleybot_nodes PUBLIC trolleybot_skills trolleybot_bt trolleybot_hw trolleybot_world_model trolleybot_common)
