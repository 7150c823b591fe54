// The realtime pace of RosRobot::step (hw::ros::pacePeriod): the period's
// deadline on the wall clock, the sleep until it, and late periods.

#include <gtest/gtest.h>

#include "hw/ros/ros_robot.h"

namespace trolleybot::hw::ros {
namespace {

TEST(PacePeriod, SleepsUntilTheNextDeadlineAndCountsOnlyLatePeriods) {
  const double period = 0.1;
  // Early: the rest of the period.
  PeriodPace p = pacePeriod(100.0, period, 100.04);
  EXPECT_DOUBLE_EQ(p.deadline, 100.1);
  EXPECT_NEAR(p.sleep, 0.06, 1e-12);
  EXPECT_FALSE(p.overrun);
  // Late by less than a millisecond: no overrun, the deadline kept, and no
  // sleep at all. Before stop 51 this slept a negative ros::WallDuration,
  // which ros_wallsleep takes unsigned: 136 years (the node stalled and
  // ignored SIGINT).
  for (const double late : {1e-9, 2e-4, 9.9e-4}) {
    p = pacePeriod(100.0, period, 100.1 + late);
    EXPECT_DOUBLE_EQ(p.deadline, 100.1) << late;
    EXPECT_EQ(p.sleep, 0.0) << late;
    EXPECT_FALSE(p.overrun) << late;
  }
  // Later: an overrun, the next period starts now.
  p = pacePeriod(100.0, period, 100.25);
  EXPECT_TRUE(p.overrun);
  EXPECT_DOUBLE_EQ(p.deadline, 100.25);
  EXPECT_EQ(p.sleep, 0.0);
}

}  // namespace
}  // namespace trolleybot::hw::ros
