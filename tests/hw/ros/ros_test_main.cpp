// The ROS tests' main: GoogleTest with the test process's own roscore.
#include <gtest/gtest.h>

#include "tests/hw/ros/ros_support.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::AddGlobalTestEnvironment(new trolleybot::testsupport::RosMaster);
  return RUN_ALL_TESTS();
}
