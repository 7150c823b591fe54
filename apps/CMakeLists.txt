include(GNUInstallDirs)
add_library(trolleybot_app
  bench_commands.cpp
  bt_commands.cpp
  cli_args.cpp
  eval_commands.cpp
  map_commands.cpp
  params.cpp
  plan_commands.cpp
  run_command.cpp
  sim_commands.cpp
  trolley_fates.cpp
  tsp_commands.cpp)
target_link_libraries(trolleybot_app PUBLIC trolleybot_nodes trolleybot_eval trolleybot_bt trolleybot_sim trolleybot_skills trolleybot_world_model trolleybot_common)


target_compile_definitions(trolleybot_app PRIVATE TROLLEYBOT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees"
  TROLLEYBOT_DATA_DIR="${TROLLEYBOT_SHARED_DATA}")

# The ROS 1 nodes and `map --bag` (docs/ros.md), when the bridge is built.
if(TROLLEYBOT_HAS_ROS)
  target_sources(trolleybot_app PRIVATE ros/bag_map.cpp)
  target_link_libraries(trolleybot_app PUBLIC trolleybot_ros)
  target_compile_definitions(trolleybot_app PUBLIC TROLLEYBOT_HAS_ROS=1)
  add_library(trolleybot_ros_app ros/mission_views.cpp ros/ros_params.cpp)
  target_link_libraries(trolleybot_ros_app PUBLIC trolleybot_app trolleybot_ros)
  target_include_directories(trolleybot_ros_app PUBLIC ${PROJECT_SOURCE_DIR})
  foreach(node trolleybot_node trolleybot_sim_node)
    if(node STREQUAL "trolleybot_node")
      add_executable(${node} ros/trolleybot_node.cpp)
    else()
      add_executable(${node} ros/sim_node.cpp)
    endif()
    target_link_libraries(${node} PRIVATE trolleybot_ros_app)
    target_compile_definitions(${node} PRIVATE TROLLEYBOT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
    install(TARGETS ${node} RUNTIME DESTINATION ${CMAKE_INSTALL_LIBDIR}/trolleybot)
  endforeach()
endif()

add_executable(trolleybot trolleybot.cpp)
target_link_libraries(trolleybot PRIVATE trolleybot_app)
target_compile_definitions(trolleybot PRIVATE TROLLEYBOT_VERSION="${PROJECT_VERSION}")

include(GNUInstallDirs)
install(TARGETS trolleybot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/config/params.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/trolleybot/config)
