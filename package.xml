<?xml version="1.0"?>
<!-- Makes the repository a ROS package for roslaunch and rospack (they find
     trolleybot_node and trolleybot_sim_node under build/ when the repository
     is on ROS_PACKAGE_PATH: docs/ros.md). It is built with plain CMake
     (scripts/setup), not catkin. -->
<package format="2">
  <name>trolleybot</name>
  <version>0.1.0</version>
  <description>Indoor exploration and simultaneous trolley collection (Gao et al.): mission executive, hybrid map, planners, simulator, and the ROS 1 bridge.</description>
  <maintainer email="team@trolleybot.invalid">trolleybot team</maintainer>
  <license>none yet</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>tf2_ros</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
