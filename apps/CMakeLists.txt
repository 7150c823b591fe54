add_library(trolleybot_app
  bt_commands.cpp
  cli_args.cpp
  eval_commands.cpp
  params.cpp
  sim_commands.cpp
  tsp_commands.cpp)
target_link_libraries(trolleybot_app PUBLIC trolleybot_eval trolleybot_bt trolleybot_sim trolleybot_skills trolleybot_world_model trolleybot_common)
target_compile_definitions(trolleybot_app PRIVATE TROLLEYBOT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(trolleybot trolleybot.cpp)
target_link_libraries(trolleybot PRIVATE trolleybot_app)
