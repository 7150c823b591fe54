#include "hw/sim/lidar.h"

#include <cmath>
#include <limits>

#include "hw/sim/rng.h"

namespace trolleybot::hw::sim {

Lidar::Lidar(const LidarOptions& options, const LidarMount& mount) : options_(options), mount_(mount) {
  for (int r = 0; r < options_.rows; ++r) {
    const double e = rowElevation(r);
    tan_elev_.push_back(std::tan(e));
    cos_elev_.push_back(std::cos(e));
    sin_elev_.push_back(std::sin(e));
  }
  for (int c = 0; c < options_.cols; ++c) {
    const double a = columnAzimuth(c);
    cos_az_.push_back(std::cos(a));
    sin_az_.push_back(std::sin(a));
  }
}

double Lidar::rowElevation(int row) const {
  return options_.vertical_fov / 2 - row * options_.vertical_fov / (options_.rows - 1);
}

double Lidar::columnAzimuth(int col) const { return 2.0 * M_PI * col / options_.cols; }

Pose2 Lidar::sensorPose(const Pose2& base_pose) const { return base_pose.compose({mount_.x, 0.0, 0.0}); }

SimScan Lidar::scan(const RayCaster& caster, const Pose2& base_pose, double stamp, uint64_t seed) const {
  const int rows = options_.rows, cols = options_.cols;
  SimScan out;
  Scan& s = out.scan;
  s.rows = rows;
  s.cols = cols;
  s.points.assign(static_cast<size_t>(rows) * cols, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  s.range.assign(static_cast<size_t>(rows) * cols, 0.0f);
  s.row_elevation.resize(rows);
  for (int r = 0; r < rows; ++r) s.row_elevation[r] = static_cast<float>(rowElevation(r));
  s.sensor_pose = sensorPose(base_pose);
  s.sensor_height = mount_.height;
  s.max_range = options_.max_range;
  s.stamp = stamp;
  out.labels.assign(static_cast<size_t>(rows) * cols, PointClass::kNone);
  out.horizontal_reach.assign(cols, static_cast<float>(options_.max_range));

  const bool noisy = options_.range_noise > 0.0 || options_.dropout > 0.0;
  Rng rng(seed);
  const Vec2 origin = s.sensor_pose.position();
  const double cy = std::cos(s.sensor_pose.yaw), sy = std::sin(s.sensor_pose.yaw);
  const double z0 = mount_.height;
  std::vector<RayInterval> intervals;
  std::vector<CeilingSpan> ceiling;
  intervals.reserve(64);
  for (int c = 0; c < cols; ++c) {
    // Horizontal direction of this column in the world frame.
    const Vec2 dir(cy * cos_az_[c] - sy * sin_az_[c], sy * cos_az_[c] + cy * sin_az_[c]);
    // The longest horizontal reach of any row is at the smallest |elevation|.
    caster.intervals(origin, dir, options_.max_range, &intervals);
    caster.ceilingSpans(origin, dir, options_.max_range, &ceiling);
    for (const auto& iv : intervals) {
      if (iv.trolley >= 0) continue;  // trolleys are see-through baskets
      if (iv.z_min <= z0 && iv.z_max >= z0) {
        out.horizontal_reach[c] = static_cast<float>(std::min(options_.max_range, iv.t_in));
        break;
      }
    }
    for (int r = 0; r < rows; ++r) {
      const double max_d = options_.max_range * cos_elev_[r];
      const RayHit hit = RayCaster::firstHit(intervals, ceiling, z0, tan_elev_[r], max_d);
      if (!hit.hit) continue;
      double range = hit.distance / cos_elev_[r];
      if (noisy) {
        if (options_.dropout > 0.0 && rng.bernoulli(options_.dropout)) continue;
        if (options_.range_noise > 0.0) range += options_.range_noise * rng.gaussian();
      }
      if (range < options_.min_range || range > options_.max_range) continue;
      const int i = r * cols + c;
      s.range[i] = static_cast<float>(range);
      s.points[i] = Eigen::Vector3f(static_cast<float>(range * cos_elev_[r] * cos_az_[c]),
                                    static_cast<float>(range * cos_elev_[r] * sin_az_[c]),
                                    static_cast<float>(range * sin_elev_[r]));
      out.labels[i] = hit.label;
    }
  }
  return out;
}

}  // namespace trolleybot::hw::sim
