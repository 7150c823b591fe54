// The trolley is sized so that the paper's proposal thresholds (Table I, Eq. 4)
// admit its LiDAR cluster seen from a few metres: footprint area in (0.25, 0.5)
// m², convex-hull volume in (0.25, 0.5) m³, inertia eigenvalue ratios in (1.0, 1.5).
// This is that check, on the simulator's own scans, with the features of
// world_model::shapeOf (footprint: 2D convex hull; volume: 3D hull, PCL/qhull).

#include "hw/sim/trolley_model.h"

#include <gtest/gtest.h>

#include <map>

#include "hw/sim/simulator.h"
#include "test_worlds.h"
#include "world_model/object_proposals.h"

namespace trolleybot::hw::sim {
namespace {

TEST(TrolleyModel, PartsStayInsideTheDocumentedEnvelope) {
  const Pose2 pose{3.0, 2.0, 0.7};
  for (const Prism& p : TrolleyModel::parts(pose, 4)) {
    EXPECT_EQ(p.label, PointClass::kTrolley);
    EXPECT_EQ(p.trolley, 4);
    EXPECT_LE(p.z_max, TrolleyModel::kHeight + 1e-9);
    for (const Vec2& v : p.footprint()) {
      const Vec2 local = pose.inverseTransform(v);
      EXPECT_LE(std::abs(local.y()), TrolleyModel::kWidth / 2 + 1e-6);
      EXPECT_LE(local.x(), TrolleyModel::kLength / 2 + 1e-6);
      EXPECT_GE(local.x(), -TrolleyModel::kLength / 2 - TrolleyModel::kHandleBehind - 0.02);
    }
  }
  const Pose2 h = TrolleyModel::handlePose(pose);
  EXPECT_NEAR((h.position() - pose.position()).norm(), TrolleyModel::kLength / 2 + TrolleyModel::kHandleBehind, 1e-9);
}

TEST(TrolleyModel, LidarClusterMeetsThePapersProposalThresholds) {
  SimOptions o;
  o.lidar.range_noise = 0.0;
  World w = testing::boxRoom(16.0, 16.0, 3.0);
  w.trolleys.push_back({{8.0, 8.0, 0.3}});
  w.start = {1.5, 1.5, 0.0};
  Simulator sim(w, o, 1);
  int views = 0;
  std::map<int, int> admitted_at;
  // From 1.5, 2, 3 and 4 m, all around (from close by, the hull of the
  // points approaches the whole footprint, handle bar included).
  for (double dist : {1.5, 2.0, 3.0, 4.0}) {
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4 + 0.2;
      const Vec2 sensor = Vec2(8.0, 8.0) + dist * Vec2(std::cos(a), std::sin(a));
      const double yaw = a + M_PI;  // facing the trolley
      const Pose2 base{sensor.x() - o.robot.lidar.x * std::cos(yaw), sensor.y() - o.robot.lidar.x * std::sin(yaw), yaw};
      const SimScan s = sim.scanFrom(base);
      std::vector<Eigen::Vector3d> pts;
      for (size_t i = 0; i < s.labels.size(); ++i) {
        if (s.labels[i] != PointClass::kTrolley) continue;
        const auto& p = s.scan.points[i];
        const Vec2 xy = s.scan.sensor_pose.transform({p.x(), p.y()});
        pts.push_back({xy.x(), xy.y(), p.z() + s.scan.sensor_height});
      }
      ASSERT_GT(pts.size(), 100u) << "dist " << dist << " view " << k;
      const world_model::ShapeFeatures sh = world_model::shapeOf(pts);
      const bool admitted = world_model::isProposal(sh, world_model::ObjectProposalOptions{});
      std::printf("trolley seen from %.1f m, view %d: %4d points, area %.3f m², hull %.3f m³, I ratios %.2f %.2f%s\n",
                  dist, k, sh.points, sh.area, sh.volume, sh.i1, sh.i2, admitted ? "" : "  (rejected)");
      ++views;
      admitted_at[static_cast<int>(dist)] += admitted;
    }
  }
  // Every view from 1.5, 2 and 3 m is admitted; from 4 m the cluster is
  // sparse (about 200 points) and the inertia ratios get noisy, most views
  // still pass.
  EXPECT_EQ(admitted_at[1], 8);
  EXPECT_EQ(admitted_at[2], 8);
  EXPECT_EQ(admitted_at[3], 8);
  EXPECT_GE(admitted_at[4], 6);
  EXPECT_EQ(views, 32);
}

}  // namespace
}  // namespace trolleybot::hw::sim
