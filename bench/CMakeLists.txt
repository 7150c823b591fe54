add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE trolleybot_sim benchmark::benchmark)

add_executable(tsp_bench tsp_bench.cpp)
target_link_libraries(tsp_bench PRIVATE trolleybot_skills)

add_executable(layout_bench layout_bench.cpp)
target_link_libraries(layout_bench PRIVATE trolleybot_world_model trolleybot_sim benchmark::benchmark)
add_executable(segmentation_bench segmentation_bench.cpp)
target_link_libraries(segmentation_bench PRIVATE trolleybot_world_model trolleybot_sim benchmark::benchmark)

add_executable(control_bench control_bench.cpp)
target_link_libraries(control_bench PRIVATE trolleybot_skills benchmark::benchmark)

add_executable(planner_bench planner_bench.cpp)
target_link_libraries(planner_bench PRIVATE trolleybot_eval trolleybot_skills trolleybot_sim ${OMPL_LIBRARIES})
target_include_directories(planner_bench SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_compile_definitions(planner_bench PRIVATE TROLLEYBOT_SHARED_DATA="${TROLLEYBOT_SHARED_DATA}")

add_executable(follow_bench follow_bench.cpp)
target_link_libraries(follow_bench PRIVATE trolleybot_eval trolleybot_skills trolleybot_sim)
target_compile_definitions(follow_bench PRIVATE TROLLEYBOT_SHARED_DATA="${TROLLEYBOT_SHARED_DATA}")

add_executable(journal_bench journal_bench.cpp)
target_link_libraries(journal_bench PRIVATE trolleybot_nodes benchmark::benchmark)
