add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE trolleybot_sim benchmark::benchmark)

add_executable(tsp_bench tsp_bench.cpp)
target_link_libraries(tsp_bench PRIVATE trolleybot_skills)

add_executable(segmentation_bench segmentation_bench.cpp)
target_link_libraries(segmentation_bench PRIVATE trolleybot_world_model trolleybot_sim benchmark::benchmark)

add_executable(control_bench control_bench.cpp)
target_link_libraries(control_bench PRIVATE trolleybot_skills benchmark::benchmark)
