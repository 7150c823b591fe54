# The mission's BT leaves and the executive: skills bound to the BT engine
# and to the robot interface (DESIGN.md: apps -> nodes -> skills, bt, hw).
add_library(trolleybot_nodes mission_context.cpp mission_nodes.cpp executive.cpp safety_check.cpp)
target_link_libraries(trolleybot_nodes PUBLIC trolleybot_skills trolleybot_bt trolleybot_hw trolleybot_world_model trolleybot_common)
