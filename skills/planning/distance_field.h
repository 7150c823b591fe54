#pragma once
/// Distance from every cell of an occupancy grid to the nearest blocked cell
/// (exact Euclidean distance transform, Felzenszwalb & Huttenlocher 2012):
/// the clearance query the planners check footprints against.

#include <vector>

#include "common/occupancy_grid.h"

namespace trolleybot::skills {

class DistanceField {
 public:
  DistanceField() = default;
  /// Occupied cells block; unknown cells block when `unknown_blocks`; outside
  /// the grid is blocked.
  DistanceField(const OccupancyGrid2D& grid, bool unknown_blocks);

  /// [m] from p to the nearest blocked cell's edge (cell centre distance less
  /// half a cell, bilinear between cell centres); 0 inside a blocked cell or
  /// outside the grid.
  double clearance(const Vec2& p) const;
  /// A lower bound on clearance(p), from the nearest cell centre (the field
  /// is 1-Lipschitz: it changes by at most half a cell diagonal from there);
  /// what the search checks, several times faster.
  double clearanceLowerBound(const Vec2& p) const {
    const double fx = (p.x() - origin_.x()) / res_, fy = (p.y() - origin_.y()) / res_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)) return 0.0;
    const size_t i = static_cast<size_t>(fy) * width_ + static_cast<size_t>(fx);
    return blocked_[i] ? 0.0 : dist_[i] - 0.7072 * res_;
  }
  /// [m] at a cell's centre.
  double cellClearance(int ix, int iy) const { return dist_[static_cast<size_t>(iy) * width_ + ix]; }
  bool blocked(int ix, int iy) const { return blocked_[static_cast<size_t>(iy) * width_ + ix] != 0; }
  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return res_; }
  const Vec2& origin() const { return origin_; }

 private:
  Vec2 origin_{0.0, 0.0};
  double res_ = 0.1;
  int width_ = 0, height_ = 0;
  std::vector<float> dist_;  ///< [m] clearance at each cell centre
  std::vector<uint8_t> blocked_;
};

}  // namespace trolleybot::skills
