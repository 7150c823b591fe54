# Scoring against the simulator's ground truth: used by apps, tests and bench,
# never by the product code (the layering test checks it).
add_library(trolleybot_eval segmentation_eval.cpp room_eval.cpp layout_eval.cpp object_eval.cpp exploration_eval.cpp)
target_link_libraries(trolleybot_eval
  PUBLIC trolleybot_world_model trolleybot_skills trolleybot_sim trolleybot_common
  PRIVATE ${OpenCV_LIBS})
target_include_directories(trolleybot_eval SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
