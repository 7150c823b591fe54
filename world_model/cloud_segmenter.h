#pragma once
/// Point-cloud segmentation of one LiDAR scan (paper Sec. III-A): Alg. 1
/// (range image, angle matrix M_θ, bidirectional BFS labelling of ground and
/// ceiling, Eq. 1) and the separation of walls from non-architectural parts
/// (Eqs. 2-3: P_contour above λ1·h_ceiling, per-layer polar occluder removal,
/// projection, blur + dilation, contours, membership). Works on common::Scan;
/// knows nothing of the simulator or ROS.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/scan.h"
#include "world_model/options.h"

namespace trolleybot::world_model {

/// h_ceiling: the ceiling height as a piecewise-constant function over the
/// floor plane, one value per ceiling cluster, kept on a coarse grid.
class CeilingMap {
 public:
  CeilingMap() = default;
  CeilingMap(const Vec2& origin, double cell, int nx, int ny);
  /// Height [m above the floor] at a map-frame point: the cell's cluster,
  /// else the nearest known cell, else `fallback`.
  double heightAt(const Vec2& p) const;
  void setCell(int ix, int iy, double h);
  /// Fills unknown cells from their nearest known neighbour (so lookups are O(1)).
  void fillUnknown();
  bool empty() const { return known_ == 0; }
  double fallback = 3.0;
  /// The distinct cluster heights, ascending.
  std::vector<double> levels;

 private:
  Vec2 origin_{0.0, 0.0};
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  std::vector<float> h_;  // NaN = unknown
  int known_ = 0;
};

/// Per-point result classes.
enum class SegmentClass : uint8_t { kInvalid = 0, kGround, kCeiling, kWall, kNonArch };

struct SegmentedScan {
  std::vector<SegmentClass> label;  ///< per scan point (row-major like Scan)
  std::vector<int> env;             ///< P_env: neither ground nor ceiling
  std::vector<int> contour;         ///< P_contour after the polar occluder removal
  std::vector<int> walls;           ///< P_walls
  std::vector<int> non_arch;        ///< P_non_arch
  CeilingMap h_ceiling;
  std::vector<Polygon2> wall_polygons;  ///< W_contour, map frame
  int invalid_points = 0;               ///< NaN, infinite or zero-range returns skipped
  std::vector<std::string> warnings;
  struct Timings {
    double range_image_ms = 0, ground_ceiling_ms = 0, contour_ms = 0, polygons_ms = 0, membership_ms = 0, total_ms = 0;
  } timings;
};

class CloudSegmenter {
 public:
  /// Throws InputError for invalid options.
  explicit CloudSegmenter(const CloudSegmenterOptions& options);
  /// Never throws for bad data: NaN/inf/zero points are skipped and counted,
  /// an empty or degenerate scan gives empty sets and a warning. Thread-safe:
  /// the image-sized working buffers are kept per thread (thread_local) and
  /// reused from scan to scan.
  SegmentedScan segment(const Scan& scan) const;
  const CloudSegmenterOptions& options() const { return options_; }

 private:
  CloudSegmenterOptions options_;
};

/// Sensor frame -> map frame for one scan, the pose's sine and cosine taken
/// once (loops over a scan's points use this, not mapPoint()).
class ScanToMap {
 public:
  explicit ScanToMap(const Scan& scan)
      : x_(scan.sensor_pose.x),
        y_(scan.sensor_pose.y),
        c_(std::cos(scan.sensor_pose.yaw)),
        s_(std::sin(scan.sensor_pose.yaw)),
        h_(scan.sensor_height) {}
  Eigen::Vector3d operator()(const Eigen::Vector3f& p) const {
    return {x_ + c_ * p.x() - s_ * p.y(), y_ + s_ * p.x() + c_ * p.y(), p.z() + h_};
  }

 private:
  double x_, y_, c_, s_, h_;
};

/// Map-frame point of scan point i (sensor pose + mount height).
inline Eigen::Vector3d mapPoint(const Scan& scan, int i) { return ScanToMap(scan)(scan.points[i]); }

/// A sensor model for clouds without ring/column order.
struct SpinningLidarModel {
  int rows = 64;
  int cols = 1024;
  double vertical_fov = M_PI / 2;  ///< symmetric, row 0 at +fov/2
  double max_range = 10.0;
};

/// Spherical projection of an unorganized sensor-frame cloud into an
/// organized Scan: each point goes to the beam row nearest its elevation and
/// the column of its azimuth; the nearest return wins a pixel.
Scan organizeCloud(const std::vector<Eigen::Vector3f>& points, const SpinningLidarModel& model,
                   const Pose2& sensor_pose, double sensor_height, double stamp = 0.0);

}  // namespace trolleybot::world_model
