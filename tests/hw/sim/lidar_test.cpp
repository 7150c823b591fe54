#include "hw/sim/lidar.h"

#include <gtest/gtest.h>

#include <map>

#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

using testing::boxRoom;

LidarOptions noiseless() {
  LidarOptions o;
  o.range_noise = 0.0;
  o.dropout = 0.0;
  return o;
}

TEST(Lidar, OrganizedScanShapeAndBeamGeometry) {
  World w = boxRoom(8.0, 6.0, 3.0);
  RayCaster rc(w);
  Lidar lidar(noiseless());
  const SimScan s = lidar.scan(rc, {4.0, 3.0, 0.0}, 1.5, 7);
  ASSERT_EQ(s.scan.rows, 64);
  ASSERT_EQ(s.scan.cols, 1024);
  ASSERT_EQ(s.scan.points.size(), 64u * 1024u);
  EXPECT_NEAR(s.scan.row_elevation.front(), M_PI / 4, 1e-6);
  EXPECT_NEAR(s.scan.row_elevation.back(), -M_PI / 4, 1e-6);
  EXPECT_DOUBLE_EQ(s.scan.stamp, 1.5);
  // In a closed room every beam returns; each point lies along its beam at its range.
  for (int r = 0; r < 64; r += 7) {
    for (int c = 0; c < 1024; c += 31) {
      const int i = s.scan.index(r, c);
      ASSERT_GT(s.scan.range[i], 0.0f);
      const Eigen::Vector3f p = s.scan.points[i];
      EXPECT_NEAR(p.norm(), s.scan.range[i], 1e-4);
      EXPECT_NEAR(std::asin(p.z() / p.norm()), s.scan.row_elevation[r], 1e-4);
      EXPECT_NEAR(std::atan2(p.y(), p.x()), wrapAngle(lidar.columnAzimuth(c)), 1e-4);
    }
  }
}

TEST(Lidar, LabelsMatchGeometry) {
  World w = boxRoom(8.0, 6.0, 3.0);
  w.solids.push_back(Prism::cylinder({6.0, 3.0}, 0.3, 0.0, kToCeiling, PointClass::kPillar));
  w.fitBounds();
  RayCaster rc(w);
  Lidar lidar(noiseless());
  const Pose2 base{3.7, 3.0, 0.0};  // sensor at x = 4.0 (mount_x 0.3)
  const SimScan s = lidar.scan(rc, base, 0.0, 1);
  std::map<PointClass, int> count;
  for (int r = 0; r < s.scan.rows; ++r)
    for (int c = 0; c < s.scan.cols; ++c) {
      const int i = s.scan.index(r, c);
      if (s.scan.range[i] <= 0) continue;
      const PointClass l = s.labels[i];
      ++count[l];
      const double z = s.scan.points[i].z() + s.scan.sensor_height;
      if (l == PointClass::kFloor) {
        EXPECT_NEAR(z, 0.0, 1e-3);
      }
      if (l == PointClass::kCeiling) {
        EXPECT_NEAR(z, 3.0, 1e-3);
      }
      if (l == PointClass::kPillar) {
        const Vec2 xy = s.scan.sensor_pose.transform({s.scan.points[i].x(), s.scan.points[i].y()});
        EXPECT_NEAR((xy - Vec2(6.0, 3.0)).norm(), 0.3, 1e-3);
      }
    }
  EXPECT_GT(count[PointClass::kFloor], 1000);
  EXPECT_GT(count[PointClass::kCeiling], 1000);
  EXPECT_GT(count[PointClass::kWall], 1000);
  EXPECT_GT(count[PointClass::kPillar], 50);
  EXPECT_EQ(count[PointClass::kTrolley], 0);
}

TEST(Lidar, NoiseAndDropoutFollowTheSeed) {
  World w = boxRoom(8.0, 6.0, 3.0);
  RayCaster rc(w);
  LidarOptions o;
  o.range_noise = 0.02;
  o.dropout = 0.1;
  Lidar lidar(o);
  const SimScan a = lidar.scan(rc, {4.0, 3.0, 0.3}, 0.0, 42);
  const SimScan b = lidar.scan(rc, {4.0, 3.0, 0.3}, 0.0, 42);
  const SimScan c = lidar.scan(rc, {4.0, 3.0, 0.3}, 0.0, 43);
  EXPECT_EQ(a.scan.range, b.scan.range);
  EXPECT_NE(a.scan.range, c.scan.range);
  int lost = 0;
  for (float r : a.scan.range) lost += r <= 0.0f;
  const double frac = static_cast<double>(lost) / a.scan.range.size();
  EXPECT_NEAR(frac, 0.1, 0.01);
  // Noise has the configured spread against the noiseless scan.
  const SimScan clean = Lidar(noiseless()).scan(rc, {4.0, 3.0, 0.3}, 0.0, 42);
  double sum2 = 0;
  int n = 0;
  for (size_t i = 0; i < a.scan.range.size(); ++i) {
    if (a.scan.range[i] <= 0 || clean.scan.range[i] <= 0) continue;
    const double d = a.scan.range[i] - clean.scan.range[i];
    sum2 += d * d;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.002);
}

TEST(Lidar, TerminalScanSeesEveryClass) {
  const World w = loadWorld("gen:terminal?seed=2&trolleys=8");
  SimOptions o;
  Simulator sim(w, o, 1);
  // From a spot near a trolley every class of the terminal shows up somewhere.
  std::map<PointClass, int> count;
  for (const auto& t : w.trolleys) {
    const Pose2 at{t.pose.x - 3.0, t.pose.y, 0.0};
    if (sim.collidesAt(at)) continue;
    const SimScan s = sim.scanFrom(at);
    for (size_t i = 0; i < s.labels.size(); ++i) ++count[s.labels[i]];
  }
  for (PointClass c : {PointClass::kFloor, PointClass::kCeiling, PointClass::kWall, PointClass::kObstacle,
                       PointClass::kPillar, PointClass::kTrolley})
    EXPECT_GT(count[c], 0) << toString(c);
}

}  // namespace
}  // namespace trolleybot::hw::sim
