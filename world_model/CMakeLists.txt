add_library(trolleybot_world_model
  cloud_segmenter.cpp
  ground_ceiling.cpp
  organize_cloud.cpp
  range_image.cpp
  wall_separation.cpp
  object_proposals.cpp
  occupancy_map.cpp
  occupancy_layers.cpp
  hybrid_mapper.cpp
  hybrid_mapper_frontiers.cpp
  hybrid_mapper_io.cpp
  hybrid_mapper_layout.cpp
  obstacle_layer.cpp
  room_segmentation.cpp
  room_layout.cpp
  scan_matcher.cpp
  scan_matcher_global.cpp
  ndt_map.cpp
  options.cpp)
target_link_libraries(trolleybot_world_model
  PUBLIC trolleybot_common
  PRIVATE ${OpenCV_LIBS} ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES} CGAL::CGAL)
target_include_directories(trolleybot_world_model SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(trolleybot_world_model PRIVATE ${PCL_DEFINITIONS})
