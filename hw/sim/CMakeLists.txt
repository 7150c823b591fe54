add_library(trolleybot_sim
  coverage.cpp
  faults.cpp
  floor_grid.cpp
  lidar.cpp
  ray_caster.cpp
  reachability.cpp
  render.cpp
  people.cpp
  route.cpp
  sweep.cpp
  scan_pcd.cpp
  sim_options.cpp
  simulator.cpp
  trolley_model.cpp
  world.cpp
  world_check.cpp
  world_generators.cpp
  world_import.cpp
  world_yaml.cpp)
target_link_libraries(trolleybot_sim
  PUBLIC trolleybot_hw trolleybot_common
  PRIVATE ${OpenCV_LIBS} PkgConfig::TINYXML2 ${PCL_LIBRARIES})
target_include_directories(trolleybot_sim SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(trolleybot_sim PRIVATE ${PCL_DEFINITIONS})
