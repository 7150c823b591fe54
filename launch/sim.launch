<?xml version="1.0"?>
<!-- The built-in simulator behind the robot's topics and the mission node
     on it (docs/ros.md). With the repository on ROS_PACKAGE_PATH:
       roslaunch trolleybot sim.launch                      # lockstep, started at once
       roslaunch trolleybot sim.launch pace:=realtime autostart:=false
       rosservice call /trolleybot_node/start               # when autostart is false
     lockstep: the simulator advances one control period when the mission has
     answered the last (deterministic, as fast as the machine allows);
     realtime: simulated time follows the wall clock (rate_factor). -->
<launch>
  <arg name="world" default="gen:office?seed=1&amp;trolleys=4"/>
  <arg name="seed" default="1"/>
  <arg name="pace" default="lockstep"/>
  <arg name="timing" default="$(eval 'simulated' if pace == 'lockstep' else 'wall')"/>
  <arg name="rate_factor" default="1.0"/>
  <arg name="autostart" default="true"/>
  <arg name="tree" default="$(find trolleybot)/trees/find_and_fetch.xml"/>
  <arg name="out" default="$(env PWD)/out/ros_mission"/>
  <arg name="dock" default="[0.0, 0.0, 0.0]"/>
  <arg name="record_bag" default=""/>

  <node pkg="trolleybot" type="trolleybot_sim_node" name="trolleybot_sim_node" output="screen" required="true">
    <param name="world" value="$(arg world)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="pace" value="$(arg pace)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="record_bag" value="$(arg record_bag)"/>
    <!-- The simulated base reads the steering angle from angular.z (an Ackermann base's convention). -->
    <param name="cmd_angle_instead_rotvel" value="true"/>
  </node>

  <node pkg="trolleybot" type="trolleybot_node" name="trolleybot_node" output="screen" required="true">
    <param name="pace" value="$(arg pace)"/>
    <param name="timing" value="$(arg timing)"/>
    <param name="autostart" value="$(arg autostart)"/>
    <param name="tree" value="$(arg tree)"/>
    <param name="out" value="$(arg out)"/>
    <rosparam param="dock" subst_value="true">$(arg dock)</rosparam>
    <param name="cmd_angle_instead_rotvel" value="true"/>
    <param name="topics/joint_states" value="/joint_states"/>
  </node>
</launch>
