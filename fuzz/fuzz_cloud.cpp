// libFuzzer target: the ROS bridge's PointCloud2 ingest (hw/ros/cloud_ingest.h).
// The input describes a cloud: its first 12 bytes the height, width and
// point step (uint32 each, clamped), one byte the number of fields (up to
// 8), 4 bytes per field (a name from the Ouster driver's, an offset, a
// datatype, a count), one byte `is_bigendian`; the rest is the data. The
// cloud converts or comes back with its reason; it never crashes.
#include <cstdint>
#include <cstring>
#include <string>

#include "hw/ros/cloud_ingest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* const kNames[] = {"x", "y", "z", "intensity", "ring", "t", "range", "reflectivity"};
  size_t at = 0;
  auto u32 = [&]() {
    uint32_t v = 0;
    if (at + 4 <= size) std::memcpy(&v, data + at, 4);
    at += 4;
    return v;
  };
  sensor_msgs::PointCloud2 cloud;
  cloud.height = u32() % 256;
  cloud.width = u32() % 4096;
  cloud.point_step = u32() % 128;
  const int fields = at < size ? data[at++] % 9 : 0;
  for (int i = 0; i < fields && at + 4 <= size; ++i, at += 4) {
    sensor_msgs::PointField f;
    f.name = kNames[data[at] % 8];
    f.offset = data[at + 1];
    f.datatype = data[at + 2] % 10;
    f.count = data[at + 3] % 3;
    cloud.fields.push_back(f);
  }
  cloud.is_bigendian = at < size && (data[at++] & 1);
  cloud.row_step = cloud.point_step * cloud.width;
  if (at < size) cloud.data.assign(data + at, data + size);
  cloud.header.stamp.fromSec(1.0);
  cloud.header.frame_id = "os_sensor";
  trolleybot::hw::ros::CloudIngestOptions options;
  const auto pose_at = [](double) { return std::optional<Eigen::Isometry3d>(Eigen::Isometry3d::Identity()); };
  trolleybot::hw::ros::cloudToScan(cloud, pose_at, options);
  return 0;
}
