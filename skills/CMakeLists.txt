add_library(trolleybot_skills
  navigator.cpp
  free_space.cpp
  sop_problem.cpp
  search_viewpoints.cpp
  target_memory.cpp
  target_selector.cpp
  trolley_registry.cpp
  target_options.cpp
  tsp_pc_solver.cpp
  tsplib_sop.cpp
  planning/distance_field.cpp
  planning/hybrid_astar.cpp
  planning/path_cost_oracle.cpp
  planning/path_smoother.cpp
  planning/sampling_planner.cpp
  planning/topological_graph.cpp
  planning/vehicle.cpp
  control/nmpc.cpp
  control/path_follower.cpp)
# Target selection will read the hybrid map; PRIVATE so that world_model's
# dependencies (PCL, OpenCV) do not reach every user of skills.
target_link_libraries(trolleybot_skills PUBLIC trolleybot_common trolleybot_world_model)
target_include_directories(trolleybot_skills SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(trolleybot_skills PRIVATE ${OMPL_LIBRARIES} PkgConfig::IPOPT)
