<?xml version="1.0"?>
<!-- The mission on a real robot: an Ouster OS1 (ouster-ros) and FAST-LIO
     already running (docs/ros.md walks through it). The node publishes only
     the transforms that are missing (map -> camera_init identity until a
     localiser provides one, body -> base_link), never a second parent.
       roslaunch trolleybot robot.launch dock:="[2.0, 1.0, 3.14]"
       rosservice call /trolleybot_node/start
     After a crash or a restart, the same launch with resume:=true continues
     the mission from out/journal (odometry_restarted:=true when FAST-LIO
     restarted too). -->
<launch>
  <arg name="params_file" default="$(find trolleybot)/config/params.yaml"/>
  <arg name="tree" default="$(find trolleybot)/trees/find_and_fetch.xml"/>
  <arg name="out" default="$(env PWD)/out/robot_mission"/>
  <arg name="dock" default="[0.0, 0.0, 0.0]"/>
  <arg name="autostart" default="false"/>
  <arg name="resume" default="false"/>
  <arg name="odometry_restarted" default="false"/>
  <!-- ouster-ros's default; the legacy driver publishes /os_cloud_node/points. -->
  <arg name="cloud_topic" default="/ouster/points"/>
  <arg name="odometry_topic" default="/Odometry"/>
  <!-- base_link in FAST-LIO's body frame [x y z roll pitch yaw] (m, rad): measure it on the robot. -->
  <arg name="body_to_base" default="[-0.3, 0.0, -1.0, 0.0, 0.0, 0.0]"/>
  <!-- false when FAST-LIO's body already is the LiDAR's frame (its default extrinsic). -->
  <arg name="publish_map_to_odom" default="true"/>
  <arg name="cmd_angle_instead_rotvel" default="false"/>

  <node pkg="trolleybot" type="trolleybot_node" name="trolleybot_node" output="screen" required="true">
    <param name="pace" value="realtime"/>
    <param name="timing" value="wall"/>
    <param name="params_file" value="$(arg params_file)"/>
    <param name="tree" value="$(arg tree)"/>
    <param name="out" value="$(arg out)"/>
    <param name="autostart" value="$(arg autostart)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="odometry_restarted" value="$(arg odometry_restarted)"/>
    <rosparam param="dock" subst_value="true">$(arg dock)</rosparam>
    <rosparam param="frames/body_to_base" subst_value="true">$(arg body_to_base)</rosparam>
    <param name="topics/cloud" value="$(arg cloud_topic)"/>
    <param name="topics/odometry" value="$(arg odometry_topic)"/>
    <param name="publish_map_to_odom" value="$(arg publish_map_to_odom)"/>
    <param name="cmd_angle_instead_rotvel" value="$(arg cmd_angle_instead_rotvel)"/>
    <!-- One period of mapping latency on the wall clock: a cloud's command
         110 ms after its stamp at the median instead of 152 (docs/ros.md). -->
    <param name="world_model/mapper/latency_periods" value="1"/>
    <!-- Any parameter of config/params.yaml, by its path, e.g.: -->
    <!-- <param name="skills/safety/margin" value="0.15"/> -->
  </node>
</launch>
