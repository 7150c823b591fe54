add_library(trolleybot_common
  errors.cpp
  occupancy_grid.cpp
  option_table.cpp
  robot_model.cpp
  text.cpp
  geometry.cpp
  yaml_node.cpp)
target_include_directories(trolleybot_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trolleybot_common PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
