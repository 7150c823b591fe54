add_library(trolleybot_common
  archive.cpp
  errors.cpp
  occupancy_grid.cpp
  option_table.cpp
  robot_model.cpp
  text.cpp
  workers.cpp
  geometry.cpp
  yaml_node.cpp)
target_include_directories(trolleybot_common PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(trolleybot_common PUBLIC Eigen3::Eigen Threads::Threads PRIVATE yaml-cpp)
