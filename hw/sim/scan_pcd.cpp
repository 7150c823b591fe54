// PCD output of simulated scans through PCL (kept out of every header).

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <limits>

#include "common/errors.h"
#include "hw/sim/render.h"

namespace trolleybot::hw::sim {

void writeScanPcd(const SimScan& s, const std::string& path) {
  pcl::PointCloud<pcl::PointXYZL> cloud;
  cloud.width = s.scan.cols;
  cloud.height = s.scan.rows;
  cloud.is_dense = false;
  cloud.points.resize(static_cast<size_t>(s.scan.rows) * s.scan.cols);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    auto& p = cloud.points[i];
    if (s.scan.range[i] > 0.0f) {
      p.x = s.scan.points[i].x();
      p.y = s.scan.points[i].y();
      p.z = s.scan.points[i].z();
    } else {
      p.x = p.y = p.z = nan;
    }
    p.label = static_cast<uint32_t>(s.labels[i]);
  }
  cloud.sensor_origin_ = Eigen::Vector4f(0.0f, 0.0f, 0.0f, 0.0f);
  if (pcl::io::savePCDFileBinary(path, cloud) != 0) throw InputError(path, "cannot write PCD file");
}

}  // namespace trolleybot::hw::sim
