# Two rooms joined by a 1.6 m door; the robot starts in the west room, the
# dock is there too, and the one trolley stands in the east room, out of
# the camera's and the LiDAR's view from the start. The ROS bridge's
# mission test (tests/hw/ros/ros_mission_test.cpp) runs in it.
name: two_rooms
ceiling: {height: 3.0}
walls:
  - {from: [0, 0], to: [14, 0], thickness: 0.2}
  - {from: [14, 0], to: [14, 6], thickness: 0.2}
  - {from: [14, 6], to: [0, 6], thickness: 0.2}
  - {from: [0, 6], to: [0, 0], thickness: 0.2}
  - {from: [7, 0], to: [7, 2.2], thickness: 0.2}
  - {from: [7, 3.8], to: [7, 6], thickness: 0.2}
trolleys:
  - {pose: [11.5, 1.6, -1.5708]}
dock: {pose: [1.6, 4.6, 3.14159], radius: 0.8}
start: [3.0, 3.0, 0.0]
