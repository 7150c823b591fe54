add_library(trolleybot_skills
  sop_problem.cpp
  target_options.cpp
  tsp_pc_solver.cpp
  tsplib_sop.cpp)
target_link_libraries(trolleybot_skills PUBLIC trolleybot_world_model trolleybot_common)
