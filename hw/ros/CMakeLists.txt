# The ROS 1 bridge: hw::Robot over roscpp (docs/ros.md). Only apps and tests use it.
add_library(trolleybot_ros
  cloud_ingest.cpp
  pose_buffer.cpp
  ros_robot.cpp)
target_link_libraries(trolleybot_ros PUBLIC trolleybot_hw trolleybot_common ros1_libraries)
