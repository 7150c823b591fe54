add_library(trolleybot_bt
  action_nodes.cpp
  basic_types.cpp
  blackboard.cpp
  builtin_nodes.cpp
  control_nodes.cpp
  decorator_nodes.cpp
  factory.cpp
  loggers.cpp
  nav2_nodes.cpp
  script.cpp
  tree_node.cpp)
target_link_libraries(trolleybot_bt PUBLIC trolleybot_common PRIVATE PkgConfig::TINYXML2)
