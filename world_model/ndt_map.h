#pragma once
/// The localiser's own map of the walls for tracking: a 2D Normal
/// Distributions Transform (Biber and Straßer, "The Normal Distributions
/// Transform: A New Approach to Laser Scan Matching", IROS 2003). Each cell
/// keeps the mean and covariance of the wall-height returns that fell in
/// it; a scan is fitted to those distributions by Gauss-Newton.
///
/// Why not the walls layer (ScanMatcher's field)? Its 0.1 m cells are
/// cleared by the rays that graze a wall on their way past, and put each
/// face where the surviving cells' centres are: the best fit of a scan to
/// the layer built from that very scan is half a degree off (measured in
/// ScanMatcher.RefiningPullsASmallOffsetBackAndLeavesTheTruthAlone's room).
/// That is harmless to a search that only applies offsets beyond a dead
/// band, but a tracker that applies every scan's fit turns it into a
/// heading that walks. The distributions keep the returns' own positions
/// (no ray clears them, no cell centre rounds them), so a wall's line is
/// where its returns are.

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "common/archive.h"
#include "common/geometry.h"

namespace trolleybot::world_model {

struct NdtOptions {
  double resolution = 0.3;  ///< [m] cell size
  int min_points = 5;       ///< a cell with fewer is not used
  int max_points = 400;     ///< beyond this, a cell's sums are halved (old returns weigh less; bounded)
  double min_sigma = 0.02;  ///< [m] floor of a cell's spread across its line (a wall is thin, not zero)
  /// [m] a wide fit's first stage's floor: it starts with the
  /// distributions this wide (a wide basin: a jump of a few decimetres),
  /// then narrows them to min_sigma (coarse to fine, as Magnusson's
  /// multi-layer NDT).
  double coarse_sigma = 0.15;
  int max_iterations = 10;          ///< Gauss-Newton
  double min_information = 0.05;    ///< share of the largest eigenvalue below which a direction is unconstrained
  double yaw_lever = 5.0;           ///< [m] a heading step weighs as this range's displacement
  double inlier_mahalanobis = 3.0;  ///< a point within this of a cell's distribution is an inlier
};

/// The result of fitting one scan.
struct NdtFit {
  bool ok = false;
  Pose2 pose;                                         ///< the sensor's pose found
  double inliers = 0.0;                               ///< share of the points near a distribution there
  double guess_inliers = 0.0;                         ///< the same at the guess
  int points = 0;                                     ///< points used
  bool constrained_x = false, constrained_y = false;  ///< the directions fixed (map frame)
  /// The fit's information at `pose` over (x, y, yaw_lever·yaw), in 1/m²:
  /// how sharply the distributions fix each direction (a corridor's axis: a
  /// small eigenvalue).
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  std::string why;  ///< why not ok
};

class NdtMap {
 public:
  explicit NdtMap(const NdtOptions& options = {}) : options_(options) {}
  /// Adds points (map frame).
  void insert(const std::vector<Vec2>& points);
  /// Fits `points` (the sensor's frame) near `guess` (the sensor's pose in
  /// the map frame). `wide`: starts on distributions coarse_sigma wide
  /// (finds a jump of a few decimetres; a tracking step does not need it).
  NdtFit fit(const std::vector<Vec2>& points, const Pose2& guess, bool wide = false) const;
  /// The share of `points` (the sensor's frame, at `pose`) with a usable
  /// cell within `radius`: how much of what the sensor sees this map holds
  /// at all (low: new ground, not a bad fit).
  double covered(const std::vector<Vec2>& points, const Pose2& pose, double radius) const;
  size_t cells() const { return cells_.size(); }
  const NdtOptions& options() const { return options_; }
  void clear() { cells_.clear(); }
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  struct Cell {
    double n = 0.0;
    double sx = 0.0, sy = 0.0;
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
  };
  /// A usable cell's mean and inverse covariance.
  struct Gaussian {
    Vec2 mean;
    double ixx, ixy, iyy;
  };
  static uint64_t key(int ix, int iy) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(ix)) << 32) | static_cast<uint32_t>(iy);
  }
  bool gaussian(int ix, int iy, double min_sigma, Gaussian* g) const;
  NdtOptions options_;
  std::unordered_map<uint64_t, Cell> cells_;
};

}  // namespace trolleybot::world_model
