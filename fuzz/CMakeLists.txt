# libFuzzer targets, one per input that enters from outside (issue #34):
# each fuzz_NAME.cpp defines LLVMFuzzerTestOneInput. With TROLLEYBOT_FUZZ
# (clang) they are fuzzers (fuzz_NAME, -fsanitize=fuzzer); in every build
# with tests, fuzz_NAME_regress runs the kept corpus (corpus/NAME) and the
# crash reproducers (crashes/NAME) through the same function as a test.
set(_fuzz_targets
  "world_yaml|trolleybot_sim"
  "tree_xml|trolleybot_nodes"
  "script|trolleybot_bt"
  "sop|trolleybot_skills"
  "params|trolleybot_app"
  "journal|trolleybot_nodes,trolleybot_sim"
  "sdf|trolleybot_sim")
if(TARGET trolleybot_ros)
  list(APPEND _fuzz_targets "cloud|trolleybot_ros")
endif()
foreach(entry ${_fuzz_targets})
  string(REPLACE "|" ";" parts "${entry}")
  string(REPLACE "," ";" parts "${parts}")
  list(GET parts 0 name)
  list(REMOVE_AT parts 0)
  if(TROLLEYBOT_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${parts})
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endif()
  if(TROLLEYBOT_BUILD_TESTS)
    add_executable(fuzz_${name}_regress fuzz_${name}.cpp regression_main.cpp)
    target_link_libraries(fuzz_${name}_regress PRIVATE ${parts})
    target_include_directories(fuzz_${name}_regress PRIVATE ${PROJECT_SOURCE_DIR})
    add_test(NAME Fuzz.${name}_CorpusAndCrashReproducersRunClean
             COMMAND fuzz_${name}_regress ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${name})
  endif()
endforeach()
