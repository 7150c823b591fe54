#pragma once
// Private to world_model/: the stages of CloudSegmenter::segment() along the
// paper's Sec. III-A, one file each —
//   range_image.cpp       the range image and the angle matrix M_θ
//   ground_ceiling.cpp    Alg. 1: ground and ceiling labelling, h_ceiling
//   wall_separation.cpp   Eqs. 2-3: P_contour and its occluders, the wall
//                         polygons W_contour, membership of P_env
//   organize_cloud.cpp    unorganized clouds -> range image order
// Each stage reads and fills the Workspace, whose image-sized buffers live on
// from scan to scan.

#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <vector>

#include "world_model/cloud_segmenter.h"

namespace trolleybot::world_model::segmentation {

/// Alg. 1 state on the range image.
struct RangeImage {
  int rows = 0, cols = 0;
  std::vector<uint8_t> valid;
  std::vector<float> x, y;  // map frame [m]
  std::vector<float> z;     // height above the floor [m]
  std::vector<float> d;     // horizontal distance from the sensor [m]
  /// M_θ, kept as its tangent |dz/dd| (what the BFS compares and multiplies
  /// with): NaN undefined, kMixedWindow where the window spans two surfaces.
  std::vector<float> slope;
  int idx(int r, int c) const { return r * cols + c; }
};

/// One column of the range image, contiguous (the fits walk along columns).
struct Column {
  const uint8_t* valid;
  const float* z;
  const float* d;
};

/// fitSlope's answer for a window that spans two surfaces (steeper than any
/// real slope, so never flat).
constexpr float kMixedWindow = std::numeric_limits<float>::max();
/// tan 60°: steeper than this is a vertical surface for the field-of-view cut.
constexpr float kSteep = 1.7320508f;

/// BFS labelling of one surface family (ground: from the lowest row up;
/// ceiling: from the highest row down). Returns per-pixel cluster ids (-1 none)
/// and fills cluster sizes / mean heights / whether seeded from the edge row.
struct Clusters {
  std::vector<int> id;
  std::vector<int> size;
  std::vector<double> sum_z;
  std::vector<bool> seeded;
};

/// What segment() keeps between calls (one per thread).
struct Workspace {
  RangeImage im;
  Clusters ground, ceiling;
  std::vector<bool> keep_ground, keep_ceiling;
  std::vector<Eigen::Vector3d> env_map;  ///< P_env in the map frame
  cv::Mat binary, mask;
  std::vector<uint8_t> in_wall;
  std::vector<int> stack;
  std::vector<uint8_t> on_wall, is_contour, column_has_wall;
};

/// The wall image: P_contour projected, blurred and dilated (`mask`), and its
/// outer contours with their holes, in pixels of `resolution` from `origin`.
struct WallImage {
  Vec2 origin{0.0, 0.0};
  double resolution = 0.05;
  int size = 0;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  bool pixel(const Eigen::Vector3d& m, int* px, int* py) const {
    *px = static_cast<int>(std::floor((m.x() - origin.x()) / resolution));
    *py = static_cast<int>(std::floor((m.y() - origin.y()) / resolution));
    return *px >= 0 && *py >= 0 && *px < size && *py < size;
  }
};

// --- range_image.cpp

/// Fills the range image from an organized scan (map-frame coordinates, the
/// horizontal distance); counts invalid returns in out->invalid_points.
/// Returns the number of valid pixels; `farthest` is the largest distance.
int fillRangeImage(const Scan& scan, RangeImage* im, SegmentedScan* out, float* farthest);

/// M_θ for the whole image, stored as slopes in image->slope.
void computeSlopes(RangeImage* image, double theta_thresh, double max_residual, double sensor_z);

// --- ground_ceiling.cpp

/// BFS labelling of one surface family; fills `out` (buffers reused).
void labelSurface(const RangeImage& im, bool ground, double sensor_z, const GroundCeilingOptions& o, Clusters* out,
                  std::vector<int>* stack_buffer);
/// Alg. 1 RemoveSmallClusters + MergeLabels: which cluster ids survive.
std::vector<bool> keepClusters(const Clusters& cl, const GroundCeilingOptions& o, bool ground);
/// Strips too narrow for a fitted tilt join a kept cluster they continue.
void completeSurface(const RangeImage& im, bool ground, double sensor_z, const GroundCeilingOptions& o,
                     const std::vector<bool>& keep, Clusters* cl, std::vector<int>* stack_buffer);
/// Alg. 1 end to end: labels ground and ceiling pixels, fills P_env (out->env
/// and work->env_map) and h_ceiling on a 1 m grid `extent` around the sensor.
void labelGroundAndCeiling(const Scan& scan, const GroundCeilingOptions& o, double extent, Workspace* work,
                           SegmentedScan* out);

// --- wall_separation.cpp

/// Eq. 3 on one polar profile (distance per column, +inf where none): marks
/// in `drop` the columns of stretches that occlude the wall behind them.
void markOccluders(const std::vector<float>& profile, const WallSeparatorOptions& ws, std::vector<uint8_t>* drop_out);
/// Eq. 2 and Eq. 3: P_contour (out->contour) from P_env.
void extractContour(const WallSeparatorOptions& ws, double sensor_z, Workspace* work, SegmentedScan* out);
/// Projection of P_contour, blur, dilation by the robot size, contours:
/// W_contour (out->wall_polygons) and the image they came from.
WallImage wallPolygons(const WallSeparatorOptions& ws, const Vec2& sensor, double extent, Workspace* work,
                       SegmentedScan* out);
/// Membership of P_env in the wall polygons (raster or the paper's KD-tree),
/// then the column check; fills out->walls, out->non_arch and their labels.
void separateWalls(const WallSeparatorOptions& ws, bool kdtree_membership, const WallImage& image, Workspace* work,
                   SegmentedScan* out);

}  // namespace trolleybot::world_model::segmentation
