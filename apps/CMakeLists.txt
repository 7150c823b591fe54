add_library(trolleybot_app
  bt_commands.cpp
  cli_args.cpp
  eval_commands.cpp
  map_commands.cpp
  params.cpp
  plan_commands.cpp
  run_command.cpp
  sim_commands.cpp
  tsp_commands.cpp)
target_link_libraries(trolleybot_app PUBLIC trolleybot_nodes trolleybot_eval trolleybot_bt trolleybot_sim trolleybot_skills trolleybot_world_model trolleybot_common)


target_compile_definitions(trolleybot_app PRIVATE TROLLEYBOT_TREES_DIR="${PROJECT_SOURCE_DIR}/trees")

add_executable(trolleybot trolleybot.cpp)
target_link_libraries(trolleybot PRIVATE trolleybot_app)
target_compile_definitions(trolleybot PRIVATE TROLLEYBOT_VERSION="${PROJECT_VERSION}")

include(GNUInstallDirs)
install(TARGETS trolleybot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/config/params.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/trolleybot/config)
