// Unorganized clouds into the range image's order (a spinning-LiDAR model),
// for the segmenter, which works on organized scans.

#include <algorithm>
#include <cmath>
#include <limits>

#include "world_model/cloud_segmenter.h"

namespace trolleybot::world_model {

Scan organizeCloud(const std::vector<Eigen::Vector3f>& points, const SpinningLidarModel& model,
                   const Pose2& sensor_pose, double sensor_height, double stamp) {
  Scan s;
  s.rows = model.rows;
  s.cols = model.cols;
  const size_t n = static_cast<size_t>(model.rows) * model.cols;
  s.points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  s.range.assign(n, 0.0f);
  s.row_elevation.resize(model.rows);
  for (int r = 0; r < model.rows; ++r)
    s.row_elevation[r] = static_cast<float>(model.vertical_fov / 2 - r * model.vertical_fov / (model.rows - 1));
  s.sensor_pose = sensor_pose;
  s.sensor_height = sensor_height;
  s.max_range = model.max_range;
  s.stamp = stamp;
  const double row_step = model.vertical_fov / (model.rows - 1);
  for (const auto& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
    const float range = p.norm();
    if (range <= 0.0f) continue;
    const double elev = std::asin(std::clamp(p.z() / range, -1.0f, 1.0f));
    const int r = static_cast<int>(std::lround((model.vertical_fov / 2 - elev) / row_step));
    if (r < 0 || r >= model.rows) continue;
    double az = std::atan2(p.y(), p.x());
    if (az < 0) az += 2 * M_PI;
    const int c = static_cast<int>(std::lround(az / (2 * M_PI) * model.cols)) % model.cols;
    const size_t i = static_cast<size_t>(r) * model.cols + c;
    if (s.range[i] == 0.0f || range < s.range[i]) {
      s.range[i] = range;
      s.points[i] = p;
    }
  }
  return s;
}

}  // namespace trolleybot::world_model
