// The PointCloud2 ingest (hw/ros/cloud_ingest.h) and the odometry buffer
// (hw/ros/pose_buffer.h): every accepted layout gives the same Scan, de-skewing
// straightens a wall seen while turning, the tilt is taken out, and malformed
// clouds are refused with their reason.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "hw/ros/cloud_ingest.h"
#include "hw/ros/pose_buffer.h"
#include "hw/ros/ros_robot.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::ros {
namespace {

Eigen::Isometry3d planarPose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// A real simulated scan of the two-room world from its start.
Scan simulatedScan() {
  sim::SimOptions o;
  sim::Simulator s(sim::loadWorld(std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml"), o, 3);
  s.step();
  s.step();
  std::optional<Scan> scan = s.pollScan();
  EXPECT_TRUE(scan.has_value());
  return *scan;
}

SensorPoseAt fixedAt(const Eigen::Isometry3d& T) {
  return [T](double) { return std::optional<Eigen::Isometry3d>(T); };
}

TEST(CloudIngest, EveryLayoutGivesTheSameScan) {
  const Scan truth = simulatedScan();
  ASSERT_GT(truth.rows, 1);
  const Eigen::Isometry3d at = planarPose(truth.sensor_pose.x, truth.sensor_pose.y, 1.0, truth.sensor_pose.yaw);
  CloudIngestOptions o;
  std::vector<Scan> got;
  for (CloudFormat f : {CloudFormat::kOuster, CloudFormat::kUnorganizedRing8, CloudFormat::kUnorganizedRing16}) {
    const sensor_msgs::PointCloud2 c = scanToCloud(truth, f, "os_lidar");
    const CloudIngestResult r = cloudToScan(c, fixedAt(at), o);
    ASSERT_TRUE(r.scan) << r.error;
    EXPECT_EQ(r.layout.beams, truth.rows);
    EXPECT_EQ(r.layout.organized, f == CloudFormat::kOuster);
    got.push_back(*r.scan);
  }
  int returns = 0;
  for (const Scan& s : got) {
    ASSERT_EQ(s.rows, truth.rows);
    ASSERT_EQ(s.cols, truth.cols);
    EXPECT_NEAR(s.sensor_pose.x, truth.sensor_pose.x, 1e-9);
    EXPECT_NEAR(s.sensor_pose.yaw, truth.sensor_pose.yaw, 1e-9);
    for (int r = 0; r < s.rows; ++r) EXPECT_NEAR(s.row_elevation[r], truth.row_elevation[r], 1e-4) << "row " << r;
    for (int i = 0; i < s.rows * s.cols; ++i) {
      ASSERT_EQ(s.range[i] > 0.0f, truth.range[i] > 0.0f) << "point " << i;
      if (truth.range[i] <= 0.0f) continue;
      ++returns;
      ASSERT_LT((s.points[i] - truth.points[i]).norm(), 1e-5f) << "point " << i;
      ASSERT_NEAR(s.range[i], truth.range[i], 1e-4f);
    }
  }
  EXPECT_GT(returns, 3 * 10000);  // a real scan, three times
}

/// A wall at x = 5 m in the world, seen by a sensor turning at `rate` rad/s
/// during a 0.1 s sweep starting at t0 = 10 s: column c is measured at t0 + c·dt.
sensor_msgs::PointCloud2 wallWhileTurning(double rate) {
  Scan s;
  s.rows = 16;
  s.cols = 512;
  s.stamp = 10.0;
  s.points.assign(s.rows * s.cols, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  s.range.assign(s.rows * s.cols, 0.0f);
  const double sweep = 0.1;
  for (int c = 0; c < s.cols; ++c) {
    const double yaw = rate * sweep * c / s.cols;     // the sensor's heading when column c fired
    const double az_s = 2.0 * M_PI * c / s.cols;      // the column's bearing in the sensor frame
    const double az = az_s + yaw;                     // ... and in the world
    if (std::cos(az) < std::cos(M_PI / 4)) continue;  // a 90 deg wedge facing the wall
    for (int r = 0; r < s.rows; ++r) {
      const double el = 0.2 - 0.4 * r / (s.rows - 1);
      const double d = 5.0 / (std::cos(az) * std::cos(el));
      const Eigen::Vector3d sensor(d * std::cos(el) * std::cos(az_s), d * std::cos(el) * std::sin(az_s),
                                   d * std::sin(el));
      s.points[s.index(r, c)] = sensor.cast<float>();
      s.range[s.index(r, c)] = static_cast<float>(sensor.norm());
    }
  }
  return scanToCloud(s, CloudFormat::kOuster, "os_lidar", static_cast<uint32_t>(1e9 * sweep / s.cols));
}

double wallSpread(const Scan& s) {
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < s.rows * s.cols; ++i)
    if (s.range[i] > 0.0f) {
      lo = std::min(lo, static_cast<double>(s.points[i].x()));
      hi = std::max(hi, static_cast<double>(s.points[i].x()));
    }
  return hi - lo;
}

TEST(CloudIngest, DeskewingStraightensAWallSeenWhileTurning) {
  const double rate = 1.5;  // rad/s: a sharp turn
  const sensor_msgs::PointCloud2 c = wallWhileTurning(rate);
  const SensorPoseAt turning = [rate](double t) {
    return std::optional<Eigen::Isometry3d>(planarPose(0, 0, 1.0, rate * (t - 10.0)));
  };
  CloudIngestOptions o;
  const CloudIngestResult corrected = cloudToScan(c, turning, o);
  ASSERT_TRUE(corrected.scan) << corrected.error;
  EXPECT_GT(corrected.deskewed, 1000);
  o.deskew = false;
  const CloudIngestResult raw = cloudToScan(c, turning, o);
  ASSERT_TRUE(raw.scan) << raw.error;
  // The wall is the plane x = 5 in the frame at the stamp: straight again.
  EXPECT_LT(wallSpread(*corrected.scan), 0.01);
  EXPECT_GT(wallSpread(*raw.scan), 0.3);
}

TEST(CloudIngest, TiltIsTakenOutWithTheOdometrysRollAndPitch) {
  // A flat floor 1 m below a sensor pitched 10 degrees down: the points come
  // out in the gravity-aligned frame, the floor level again.
  Scan s;
  s.rows = 8;
  s.cols = 64;
  s.stamp = 3.0;
  s.points.assign(s.rows * s.cols, Eigen::Vector3f::Zero());
  s.range.assign(s.rows * s.cols, 0.0f);
  const Eigen::Matrix3d pitch = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const double az = 2 * M_PI * c / s.cols, el = -0.35 - 0.05 * r;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const Eigen::Vector3d world = dir * (1.0 / -dir.z());      // on the floor z = -1
      const Eigen::Vector3d sensor = pitch.transpose() * world;  // as the tilted sensor measures it
      if (sensor.norm() > 9.0) continue;
      s.points[s.index(r, c)] = sensor.cast<float>();
      s.range[s.index(r, c)] = static_cast<float>(sensor.norm());
    }
  Eigen::Isometry3d T = planarPose(2, 3, 1, 0.7);
  T.linear() = T.linear() * pitch;
  const CloudIngestResult r = cloudToScan(scanToCloud(s, CloudFormat::kOuster, "os_lidar"), fixedAt(T), {});
  ASSERT_TRUE(r.scan) << r.error;
  EXPECT_NEAR(r.scan->sensor_pose.yaw, 0.7, 1e-9);
  int n = 0;
  for (int i = 0; i < r.scan->rows * r.scan->cols; ++i)
    if (r.scan->range[i] > 0.0f) {
      EXPECT_NEAR(r.scan->points[i].z(), -1.0, 1e-4);
      ++n;
    }
  EXPECT_GT(n, 200);
}

sensor_msgs::PointCloud2 smallCloud() {
  Scan s;
  s.rows = 4;
  s.cols = 32;
  s.stamp = 1.0;
  s.points.assign(s.rows * s.cols, Eigen::Vector3f::Zero());
  s.range.assign(s.rows * s.cols, 0.0f);
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const double az = 2 * M_PI * c / s.cols, el = 0.1 - 0.05 * r;
      s.points[s.index(r, c)] =
          Eigen::Vector3f(3 * std::cos(el) * std::cos(az), 3 * std::cos(el) * std::sin(az), 3 * std::sin(el));
      s.range[s.index(r, c)] = 3.0f;
    }
  return scanToCloud(s, CloudFormat::kOuster, "os_lidar");
}

void setX(sensor_msgs::PointCloud2* c, size_t point, float v) {
  std::memcpy(c->data.data() + point * c->point_step, &v, 4);
}

TEST(CloudIngest, MalformedCloudsAreRefusedWithTheirReason) {
  const SensorPoseAt at = fixedAt(Eigen::Isometry3d::Identity());
  const CloudIngestOptions o;
  ASSERT_TRUE(cloudToScan(smallCloud(), at, o).scan);
  struct Case {
    const char* what;
    std::function<void(sensor_msgs::PointCloud2*)> spoil;
    const char* reason;
  };
  const std::vector<Case> cases{
      {"empty",
       [](sensor_msgs::PointCloud2* c) {
         c->width = 0;
         c->data.clear();
       },
       "empty cloud"},
      {"short data", [](sensor_msgs::PointCloud2* c) { c->data.resize(c->data.size() / 2); },
       "bytes, the header promises"},
      {"missing x", [](sensor_msgs::PointCloud2* c) { c->fields.erase(c->fields.begin()); }, "field 'x' is missing"},
      {"float64 y", [](sensor_msgs::PointCloud2* c) { c->fields[1].datatype = sensor_msgs::PointField::FLOAT64; },
       "field 'y' is float64, expected float32"},
      {"uint32 ring",
       [](sensor_msgs::PointCloud2* c) {
         for (auto& f : c->fields)
           if (f.name == "ring") f.datatype = sensor_msgs::PointField::UINT32;
       },
       "field 'ring' is uint32"},
      {"float t",
       [](sensor_msgs::PointCloud2* c) {
         for (auto& f : c->fields)
           if (f.name == "t") f.datatype = sensor_msgs::PointField::FLOAT32;
       },
       "field 't' is float32"},
      {"field past the point", [](sensor_msgs::PointCloud2* c) { c->fields[2].offset = 46; }, "does not fit a point"},
      {"big endian", [](sensor_msgs::PointCloud2* c) { c->is_bigendian = true; }, "big-endian"},
      {"row_step", [](sensor_msgs::PointCloud2* c) { c->row_step = 3; }, "row_step 3"},
      {"unorganized without ring",
       [](sensor_msgs::PointCloud2* c) {
         c->width *= c->height;
         c->height = 1;
         c->row_step = c->width * c->point_step;
         c->fields.erase(std::remove_if(c->fields.begin(), c->fields.end(), [](auto& f) { return f.name == "ring"; }),
                         c->fields.end());
       },
       "needs a 'ring' field"},
      {"all NaN",
       [](sensor_msgs::PointCloud2* c) {
         for (size_t i = 0; i < c->width * c->height; ++i) setX(c, i, std::numeric_limits<float>::quiet_NaN());
       },
       "no return in range"},
  };
  for (const Case& k : cases) {
    sensor_msgs::PointCloud2 c = smallCloud();
    k.spoil(&c);
    const CloudIngestResult r = cloudToScan(c, at, o);
    EXPECT_FALSE(r.scan) << k.what;
    EXPECT_NE(r.error.find(k.reason), std::string::npos) << k.what << ": " << r.error;
  }
  // Larger than the limit.
  CloudIngestOptions small = o;
  small.max_points = 10;
  EXPECT_NE(cloudToScan(smallCloud(), at, small).error.find("larger than the limit"), std::string::npos);
  // No pose at the stamp.
  EXPECT_NE(cloudToScan(
                smallCloud(), [](double) { return std::optional<Eigen::Isometry3d>(); }, o)
                .error.find("no sensor pose"),
            std::string::npos);
  // Infinite and NaN points are dropped and counted; the rest is a scan.
  sensor_msgs::PointCloud2 c = smallCloud();
  setX(&c, 3, std::numeric_limits<float>::infinity());
  setX(&c, 7, std::numeric_limits<float>::quiet_NaN());
  const CloudIngestResult r = cloudToScan(c, at, o);
  ASSERT_TRUE(r.scan) << r.error;
  EXPECT_EQ(r.non_finite, 2);
}

TEST(CloudIngest, TheDriversBeamAnglesOrderTheRows) {
  // ouster-ros's metadata names each beam's altitude; with them the rows
  // need no estimate (a beam with no return keeps its place).
  const std::vector<float> deg =
      beamAltitudeAngles(R"({"lidar_mode": "1024x10", "beam_altitude_angles": [5.7, 1.9, -1.9, -5.7], "x": [1]})");
  ASSERT_EQ(deg.size(), 4u);
  EXPECT_FLOAT_EQ(deg[0], 5.7f);
  EXPECT_FLOAT_EQ(deg[3], -5.7f);
  EXPECT_TRUE(beamAltitudeAngles(R"({"beam_altitude_angles": [5.7, 190]})").empty());
  EXPECT_TRUE(beamAltitudeAngles(R"({"lidar_mode": "1024x10"})").empty());
  CloudIngestOptions o;
  for (float d : {-5.7f, -1.9f, 1.9f, 5.7f}) o.beam_elevation.push_back(d * static_cast<float>(M_PI / 180.0));
  // smallCloud's rows as rings in reverse (ring 0 the lowest, as Velodyne numbers them).
  const CloudIngestResult r = cloudToScan(smallCloud(), fixedAt(Eigen::Isometry3d::Identity()), o);
  ASSERT_TRUE(r.scan) << r.error;
  EXPECT_FLOAT_EQ(r.scan->row_elevation[0], 5.7f * static_cast<float>(M_PI / 180.0));
  // The cloud's row 3 (the given -> sorted order reverses it) is now row 0.
  EXPECT_NEAR(r.scan->points[r.scan->index(0, 0)].z(), 3 * std::sin(0.1 - 0.05 * 3), 1e-5);
}

TEST(PoseBuffer, InterpolatesByStampAndNeverAcrossAJump) {
  PoseBuffer b;
  EXPECT_FALSE(b.at(1.0));
  EXPECT_EQ(b.add(1.0, planarPose(0, 0, 0, 0)), PoseBuffer::Added::kOk);
  EXPECT_EQ(b.add(1.1, planarPose(0.1, 0, 0, 0.1)), PoseBuffer::Added::kOk);
  const auto mid = b.at(1.05);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->translation().x(), 0.05, 1e-9);
  EXPECT_NEAR(yawOf(mid->rotation()), 0.05, 1e-9);
  EXPECT_TRUE(b.at(1.13));  // a little extrapolation
  EXPECT_FALSE(b.at(1.3));  // not more
  EXPECT_FALSE(b.at(0.9));  // nothing before the first
  EXPECT_EQ(b.add(1.05, planarPose(0, 0, 0, 0)), PoseBuffer::Added::kOutOfOrder);
  Eigen::Isometry3d nan = planarPose(0, 0, 0, 0);
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(b.add(1.15, nan), PoseBuffer::Added::kNotFinite);
  // A relocalisation: 2 m in 0.1 s. Absorbed: the pose stays where it was,
  // what follows moves on from there.
  EXPECT_EQ(b.add(1.2, planarPose(2.1, 0, 0, 0.2)), PoseBuffer::Added::kJump);
  EXPECT_EQ(b.jumps(), 1);
  EXPECT_FALSE(b.at(1.15));  // across the jump
  ASSERT_TRUE(b.at(1.2));
  EXPECT_NEAR(b.at(1.2)->translation().x(), 0.1, 1e-9);
  EXPECT_NEAR(yawOf(b.at(1.2)->rotation()), 0.1, 1e-9);
  EXPECT_EQ(b.add(1.3, planarPose(2.2, 0, 0, 0.3)), PoseBuffer::Added::kOk);
  ASSERT_TRUE(b.at(1.3));
  EXPECT_NEAR((b.at(1.3)->translation() - b.at(1.2)->translation()).norm(), 0.1, 1e-9);
  EXPECT_NEAR(yawOf(b.at(1.3)->rotation()), 0.2, 1e-9);
  EXPECT_NEAR(b.correction().translation().norm(), 2.0, 0.05);
  // Kept as received, the jump moves the pose.
  PoseBufferOptions raw;
  raw.absorb_jumps = false;
  PoseBuffer k(raw);
  k.add(1.0, planarPose(0, 0, 0, 0));
  EXPECT_EQ(k.add(1.1, planarPose(3, 0, 0, 0)), PoseBuffer::Added::kJump);
  EXPECT_NEAR(k.at(1.1)->translation().x(), 3.0, 1e-9);
}

}  // namespace
}  // namespace trolleybot::hw::ros
