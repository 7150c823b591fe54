add_library(trolleybot_bt
  basic_types.cpp
  blackboard.cpp
  builtin_nodes.cpp
  factory.cpp
  loggers.cpp
  script.cpp
  tree_node.cpp)
target_link_libraries(trolleybot_bt PUBLIC trolleybot_common PRIVATE PkgConfig::TINYXML2)
