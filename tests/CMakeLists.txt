include(GoogleTest)

# One executable per source folder, mirroring the tree; tests are registered
# with CTest one by one (gtest_discover_tests).
function(trolleybot_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    TROLLEYBOT_SHARED_DATA="${TROLLEYBOT_SHARED_DATA}"
    TROLLEYBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# The layering test reads every target's direct links from this file.
set(_graph "")
foreach(t trolleybot_common trolleybot_bt trolleybot_world_model trolleybot_skills trolleybot_hw trolleybot_sim trolleybot_ros trolleybot_eval trolleybot_nodes trolleybot_app)
  if(TARGET ${t})
    get_target_property(_type ${t} TYPE)
    if(_type STREQUAL "INTERFACE_LIBRARY")
      string(APPEND _graph "${t}: $<TARGET_PROPERTY:${t},INTERFACE_LINK_LIBRARIES>\n")
    else()
      string(APPEND _graph "${t}: $<TARGET_PROPERTY:${t},LINK_LIBRARIES>\n")
    endif()
  endif()
endforeach()
file(GENERATE OUTPUT "${PROJECT_BINARY_DIR}/link_graph.txt" CONTENT "${_graph}")

# The layout of every C++ file (.clang-format), checked when clang-format is there.
find_program(CLANG_FORMAT_PROGRAM clang-format)
if(CLANG_FORMAT_PROGRAM)
  add_test(NAME Format.SourcesFollowClangFormat COMMAND ${PROJECT_SOURCE_DIR}/scripts/format --check)
endif()

trolleybot_test(layering_test
  SOURCES layering_test.cpp
  LIBS trolleybot_common)
target_compile_definitions(layering_test PRIVATE TROLLEYBOT_BINARY_DIR="${PROJECT_BINARY_DIR}")

trolleybot_test(common_test
  SOURCES common/geometry_test.cpp common/yaml_node_test.cpp common/occupancy_grid_test.cpp common/workers_test.cpp
    common/archive_test.cpp
  LIBS trolleybot_common)

trolleybot_test(sim_test
  SOURCES
    hw/sim/ray_caster_test.cpp
    hw/sim/lidar_test.cpp
    hw/sim/world_yaml_test.cpp
    hw/sim/world_import_test.cpp
    hw/sim/world_generators_test.cpp
    hw/sim/simulator_test.cpp
    hw/sim/faults_test.cpp
    hw/sim/coverage_test.cpp
    hw/sim/reachability_test.cpp
    hw/sim/trolley_model_test.cpp
  LIBS trolleybot_sim trolleybot_world_model ${PCL_LIBRARIES} ${OpenCV_LIBS})
target_include_directories(sim_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

trolleybot_test(apps_test
  SOURCES apps/params_test.cpp apps/cli_test.cpp apps/trolley_fates_test.cpp
  LIBS trolleybot_app ${PCL_LIBRARIES})
target_include_directories(apps_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(apps_test PRIVATE TROLLEYBOT_BIN="$<TARGET_FILE:trolleybot>")
add_dependencies(apps_test trolleybot)

trolleybot_test(skills_test
  SOURCES skills/tsp_pc_solver_test.cpp skills/hybrid_astar_test.cpp skills/nmpc_test.cpp skills/path_cost_oracle_test.cpp
    skills/topological_graph_test.cpp skills/path_smoother_test.cpp skills/target_memory_test.cpp
    skills/target_strategy_test.cpp skills/search_viewpoints_test.cpp
  LIBS trolleybot_skills)

# The path follower drives the simulator: a skills test that needs hw/sim.
trolleybot_test(control_test
  SOURCES skills/path_follower_test.cpp
  LIBS trolleybot_skills trolleybot_sim)

trolleybot_test(bt_test
  SOURCES bt/controls_test.cpp bt/decorators_test.cpp bt/blackboard_script_test.cpp bt/xml_loading_test.cpp
    bt/nav2_nodes_test.cpp bt/ports_test.cpp bt/data_flow_test.cpp
  LIBS trolleybot_bt)

trolleybot_test(world_model_test
  SOURCES
    world_model/cloud_segmenter_test.cpp
    world_model/object_proposals_test.cpp
    world_model/occupancy_map_test.cpp
    world_model/segmentation_stages_test.cpp
    world_model/room_segmentation_test.cpp
    world_model/occupancy_layers_test.cpp
    world_model/hybrid_mapper_test.cpp
    world_model/obstacle_layer_test.cpp
  LIBS trolleybot_eval trolleybot_world_model ${OpenCV_LIBS})
target_include_directories(world_model_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The mission: nodes, trees and the executive on the simulator.
trolleybot_test(mission_test
  SOURCES nodes/mission_test.cpp nodes/mission_nodes_test.cpp nodes/tree_edits_test.cpp skills/mission_skills_test.cpp nodes/safety_check_test.cpp
    nodes/loop_test.cpp nodes/faults_mission_test.cpp nodes/journal_test.cpp nodes/localizer_test.cpp
  LIBS trolleybot_nodes trolleybot_sim)

# The ROS 1 bridge (registered only when it is built).
if(TROLLEYBOT_HAS_ROS)
  trolleybot_test(ros_test
    SOURCES hw/ros/cloud_ingest_test.cpp hw/ros/pace_test.cpp
    LIBS trolleybot_ros trolleybot_sim)
  # Against a real roscore (each test starts its own on a free port) and the
  # nodes as processes: their own main (the roscore environment).
  add_executable(ros_node_test hw/ros/ros_test_main.cpp hw/ros/ros_mission_test.cpp hw/ros/ros_faults_test.cpp hw/ros/ros_bag_test.cpp)
  target_link_libraries(ros_node_test PRIVATE trolleybot_app trolleybot_ros trolleybot_sim GTest::gtest)
  target_include_directories(ros_node_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(ros_node_test PRIVATE
    TROLLEYBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TROLLEYBOT_BIN="$<TARGET_FILE:trolleybot>"
    TROLLEYBOT_NODE_BIN="$<TARGET_FILE:trolleybot_node>"
    TROLLEYBOT_SIM_NODE_BIN="$<TARGET_FILE:trolleybot_sim_node>")
  add_dependencies(ros_node_test trolleybot trolleybot_node trolleybot_sim_node)
  gtest_discover_tests(ros_node_test DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
endif()
