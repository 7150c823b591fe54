// The trolley is sized so that the paper's proposal thresholds (Table I, Eq. 4)
// admit its LiDAR cluster seen from a few metres: footprint area in (0.25, 0.5)
// m², convex-hull volume in (0.25, 0.5) m³, inertia eigenvalue ratios in (1.0, 1.5).
// This is that check, on the simulator's own scans. The footprint area is the
// projected points' 2D convex hull, the volume their 3D hull (PCL / qhull).

#include "hw/sim/trolley_model.h"

#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>

#include <Eigen/Eigenvalues>
#include <map>

#include "hw/sim/simulator.h"
#include "test_worlds.h"

namespace trolleybot::hw::sim {
namespace {

struct Shape {
  double area, volume, i1, i2;
  int points;
};

Shape shapeOf(const std::vector<Eigen::Vector3d>& pts) {
  Shape s{};
  s.points = static_cast<int>(pts.size());
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::PointXYZ>::Ptr flat(new pcl::PointCloud<pcl::PointXYZ>);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) {
    cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    flat->push_back(pcl::PointXYZ(p.x(), p.y(), 0.0));
    c += p;
  }
  c /= pts.size();
  // Volume of the 3D hull by the divergence theorem over its triangles (qhull
  // facets, oriented outwards by PCL), relative to the centroid.
  pcl::ConvexHull<pcl::PointXYZ> hull3;
  hull3.setInputCloud(cloud);
  hull3.setDimension(3);
  pcl::PointCloud<pcl::PointXYZ> verts;
  std::vector<pcl::Vertices> facets;
  hull3.reconstruct(verts, facets);
  Eigen::Vector3d inner = Eigen::Vector3d::Zero();
  for (const auto& v : verts) inner += Eigen::Vector3d(v.x, v.y, v.z);
  inner /= verts.size();
  s.volume = 0.0;
  for (const auto& f : facets) {
    for (size_t k = 1; k + 1 < f.vertices.size(); ++k) {
      const auto& a = verts[f.vertices[0]];
      const auto& b = verts[f.vertices[k]];
      const auto& d = verts[f.vertices[k + 1]];
      const Eigen::Vector3d pa = Eigen::Vector3d(a.x, a.y, a.z) - inner;
      const Eigen::Vector3d pb = Eigen::Vector3d(b.x, b.y, b.z) - inner;
      const Eigen::Vector3d pd = Eigen::Vector3d(d.x, d.y, d.z) - inner;
      s.volume += std::abs(pa.dot(pb.cross(pd))) / 6.0;
    }
  }
  // Footprint: area of the projected points' 2D hull (shoelace over its vertices).
  pcl::ConvexHull<pcl::PointXYZ> hull2;
  hull2.setInputCloud(flat);
  hull2.setDimension(2);
  pcl::PointCloud<pcl::PointXYZ> ring;
  hull2.reconstruct(ring);
  Polygon2 poly;
  for (const auto& v : ring) poly.push_back({v.x, v.y});
  s.area = std::abs(signedArea(poly));
  // Inertia tensor of unit point masses about the centroid.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d r = p - c;
    inertia += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(inertia);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  s.i1 = ev[2] / ev[1];
  s.i2 = ev[1] / ev[0];
  return s;
}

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
  // From 2, 3 and 4 m, all around.
  for (double dist : {2.0, 3.0, 4.0}) {
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4 + 0.2;
      const Vec2 sensor = Vec2(8.0, 8.0) + dist * Vec2(std::cos(a), std::sin(a));
      const double yaw = a + M_PI;  // facing the trolley
      const Pose2 base{sensor.x() - o.lidar.mount_x * std::cos(yaw), sensor.y() - o.lidar.mount_x * std::sin(yaw), yaw};
      const SimScan s = sim.scanFrom(base);
      std::vector<Eigen::Vector3d> pts;
      for (size_t i = 0; i < s.labels.size(); ++i) {
        if (s.labels[i] != PointClass::kTrolley) continue;
        const auto& p = s.scan.points[i];
        const Vec2 xy = s.scan.sensor_pose.transform({p.x(), p.y()});
        pts.push_back({xy.x(), xy.y(), p.z() + s.scan.sensor_height});
      }
      ASSERT_GT(pts.size(), 100u) << "dist " << dist << " view " << k;
      const Shape sh = shapeOf(pts);
      const bool admitted = sh.area > 0.25 && sh.area < 0.5 && sh.volume > 0.25 && sh.volume < 0.5 && sh.i1 > 1.0 &&
                            sh.i1 < 1.5 && sh.i2 > 1.0 && sh.i2 < 1.5;
      std::printf("trolley seen from %.0f m, view %d: %4d points, area %.3f m², hull %.3f m³, I ratios %.2f %.2f%s\n",
                  dist, k, sh.points, sh.area, sh.volume, sh.i1, sh.i2, admitted ? "" : "  (rejected)");
      ++views;
      admitted_at[static_cast<int>(dist)] += admitted;
    }
  }
  // Every view from 2 and 3 m is admitted; from 4 m the cluster is sparse
  // (about 200 points) and the inertia ratios get noisy, most views still pass.
  EXPECT_EQ(admitted_at[2], 8);
  EXPECT_EQ(admitted_at[3], 8);
  EXPECT_GE(admitted_at[4], 6);
  EXPECT_EQ(views, 24);
}

}  // namespace
}  // namespace trolleybot::hw::sim
