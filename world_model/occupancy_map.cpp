#include "world_model/occupancy_map.h"

#include <octomap/OcTree.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/errors.h"

namespace trolleybot::world_model {

// ------------------------------------------------------------------ grid

std::vector<FrontierCluster> findFrontiers(const OccupancyGrid2D& g, int min_cells) {
  std::vector<FrontierCluster> out;
  if (g.width <= 0 || g.height <= 0) return out;
  auto cell = [&](int x, int y) {
    return x < 0 || y < 0 || x >= g.width || y >= g.height ? Cell::kUnknown
                                                           : g.cells[static_cast<size_t>(y) * g.width + x];
  };
  std::vector<uint8_t> frontier(g.cells.size(), 0);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (cell(x, y) != Cell::kFree) continue;
      frontier[static_cast<size_t>(y) * g.width + x] =
          cell(x - 1, y) == Cell::kUnknown || cell(x + 1, y) == Cell::kUnknown || cell(x, y - 1) == Cell::kUnknown ||
          cell(x, y + 1) == Cell::kUnknown;
    }
  return clusterMarkedCells(std::move(frontier), g, min_cells);
}

std::vector<FrontierCluster> clusterMarkedCells(std::vector<uint8_t> mark, const OccupancyGrid2D& g, int min_cells) {
  std::vector<FrontierCluster> out;
  if (mark.size() != g.cells.size()) return out;
  std::vector<int> stack;
  for (int start = 0; start < static_cast<int>(mark.size()); ++start) {
    if (!mark[start]) continue;
    FrontierCluster c;
    mark[start] = 0;
    stack.assign(1, start);
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      const int x = k % g.width, y = k / g.width;
      c.cells.push_back(g.center(x, y));
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
          const int j = ny * g.width + nx;
          if (mark[j]) {
            mark[j] = 0;
            stack.push_back(j);
          }
        }
    }
    if (static_cast<int>(c.cells.size()) < min_cells) continue;
    for (const Vec2& p : c.cells) c.centroid += p;
    c.centroid /= static_cast<double>(c.cells.size());
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<FrontierCluster> splitFrontiers(const std::vector<FrontierCluster>& clusters, double max_length) {
  std::vector<FrontierCluster> out;
  for (const FrontierCluster& c : clusters) {
    if (c.cells.empty()) continue;
    // Principal axis of the cell centres.
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const Vec2& p : c.cells) cov += (p - c.centroid) * (p - c.centroid).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const Vec2 axis = es.eigenvectors().col(1);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec2& p : c.cells) {
      const double t = (p - c.centroid).dot(axis);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    const int pieces = max_length > 0.0 ? std::max(1, static_cast<int>(std::ceil((hi - lo) / max_length - 1e-9))) : 1;
    std::vector<FrontierCluster> parts(pieces);
    for (const Vec2& p : c.cells) {
      const double t = (p - c.centroid).dot(axis);
      const int k = std::min(pieces - 1, static_cast<int>((t - lo) / (hi - lo + 1e-12) * pieces));
      parts[k].cells.push_back(p);
    }
    for (FrontierCluster& part : parts) {
      if (part.cells.empty()) continue;
      Vec2 mean = Vec2::Zero();
      for (const Vec2& p : part.cells) mean += p;
      mean /= static_cast<double>(part.cells.size());
      part.centroid = *std::min_element(part.cells.begin(), part.cells.end(), [&](const Vec2& a, const Vec2& b) {
        return (a - mean).squaredNorm() < (b - mean).squaredNorm();
      });
      out.push_back(std::move(part));
    }
  }
  return out;
}

// ------------------------------------------------------------------ octree

struct OccupancyMap::Impl {
  explicit Impl(double res) : tree(res) {}
  octomap::OcTree tree;
};

OccupancyMap::OccupancyMap(const OccupancyOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("occupancy map options", why);
  impl_ = std::make_unique<Impl>(options_.resolution);
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

size_t OccupancyMap::leafCount() const { return impl_->tree.getNumLeafNodes(); }

bool OccupancyMap::insert(const Scan& scan, const SegmentedScan& seg) {
  if (seg.label.size() != scan.points.size() || scan.points.empty() || !scan.sensor_pose.isFinite() ||
      !std::isfinite(scan.sensor_height))
    return false;
  octomap::OcTree& tree = impl_->tree;
  const octomap::point3d origin(static_cast<float>(scan.sensor_pose.x), static_cast<float>(scan.sensor_pose.y),
                                static_cast<float>(scan.sensor_height));
  const double max_range = options_.max_range;
  // Every wall, non-architectural and floor return is a beam: the voxels it
  // crosses are free, its endpoint voxel occupied (OctoMap's ray insertion,
  // one ray per endpoint voxel). Floor endpoints lie below band_low, so they
  // never block the robot in M_o; the voxels just above the floor that the
  // beams to it cross are what makes the floor free.
  octomap::Pointcloud cloud;
  cloud.reserve(seg.label.size());
  const ScanToMap to_map(scan);
  for (size_t i = 0; i < seg.label.size(); ++i) {
    const SegmentClass c = seg.label[i];
    if (c != SegmentClass::kWall && c != SegmentClass::kNonArch && c != SegmentClass::kGround) continue;
    const Eigen::Vector3d m = to_map(scan.points[i]);
    // Beams to points above the band cross it only near the robot, where
    // the beams to the floor and to the band already pass: M_o does not
    // need them, and they are half of the ray casting.
    if (!m.allFinite() || m.z() > options_.band_high + options_.resolution) continue;
    cloud.push_back(static_cast<float>(m.x()), static_cast<float>(m.y()), static_cast<float>(m.z()));
  }
  tree.insertPointCloud(cloud, origin, max_range, /*lazy_eval=*/true, /*discretize=*/true);
  tree.updateInnerOccupancy();
  ++scans_;
  // What this scan can have changed: the box of its beams (sensor and
  // endpoints, cut at max_range), one cell wider.
  Vec2 lo = scan.sensor_pose.position(), hi = lo;
  const Vec2 sensor = lo;
  for (size_t k = 0; k < cloud.size(); ++k) {
    Vec2 p(cloud[k].x(), cloud[k].y());
    const double d = (p - sensor).norm();
    if (d > max_range) p = sensor + (p - sensor) * (max_range / d);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2 pad(2 * options_.resolution, 2 * options_.resolution);
  dirty_lo_ = dirty_ ? dirty_lo_.cwiseMin(lo - pad) : Vec2(lo - pad);
  dirty_hi_ = dirty_ ? dirty_hi_.cwiseMax(hi + pad) : Vec2(hi + pad);
  dirty_ = true;
  return true;
}

const OccupancyGrid2D& OccupancyMap::project() {
  const octomap::OcTree& tree = impl_->tree;
  if (!dirty_ || tree.size() == 0) return grid_;
  const double res = options_.resolution;
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  // Cells on OctoMap's voxel lattice (boundaries at multiples of res).
  const Vec2 origin(std::floor(x0 / res + 1e-6) * res, std::floor(y0 / res + 1e-6) * res);
  const int width = static_cast<int>(std::ceil((x1 - origin.x()) / res - 1e-6));
  const int height = static_cast<int>(std::ceil((y1 - origin.y()) / res - 1e-6));
  if (width != grid_.width || height != grid_.height || (origin - grid_.origin).norm() > 1e-9) {
    // The map grew: a larger grid keeping what is known.
    OccupancyGrid2D g;
    g.resolution = res;
    g.origin = origin;
    g.width = width;
    g.height = height;
    g.cells.assign(static_cast<size_t>(width) * height, Cell::kUnknown);
    for (int iy = 0; iy < grid_.height; ++iy)
      for (int ix = 0; ix < grid_.width; ++ix) {
        const int jx = ix + static_cast<int>(std::lround((grid_.origin.x() - origin.x()) / res));
        const int jy = iy + static_cast<int>(std::lround((grid_.origin.y() - origin.y()) / res));
        if (jx >= 0 && jy >= 0 && jx < width && jy < height)
          g.cells[static_cast<size_t>(jy) * width + jx] = grid_.cells[static_cast<size_t>(iy) * grid_.width + ix];
      }
    grid_ = std::move(g);
  }
  // Recompute the cells the new scans can have changed.
  const int cx0 = std::max(0, static_cast<int>(std::floor((dirty_lo_.x() - origin.x()) / res)));
  const int cy0 = std::max(0, static_cast<int>(std::floor((dirty_lo_.y() - origin.y()) / res)));
  const int cx1 = std::min(width - 1, static_cast<int>(std::ceil((dirty_hi_.x() - origin.x()) / res)));
  const int cy1 = std::min(height - 1, static_cast<int>(std::ceil((dirty_hi_.y() - origin.y()) / res)));
  dirty_ = false;
  if (cx0 > cx1 || cy0 > cy1) return grid_;
  for (int iy = cy0; iy <= cy1; ++iy)
    std::fill_n(grid_.cells.begin() + static_cast<size_t>(iy) * width + cx0, cx1 - cx0 + 1, Cell::kUnknown);
  const octomap::point3d lo(static_cast<float>(origin.x() + cx0 * res), static_cast<float>(origin.y() + cy0 * res),
                            -1.0f);
  const octomap::point3d hi(static_cast<float>(origin.x() + (cx1 + 1) * res - 1e-4),
                            static_cast<float>(origin.y() + (cy1 + 1) * res - 1e-4),
                            static_cast<float>(options_.band_high));
  for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
    const double s = it.getSize(), cz = it.getZ();
    const bool occupied = tree.isNodeOccupied(*it);
    // Occupied only counts inside the robot's band; free anywhere below its top.
    if (occupied && (cz + s / 2 <= options_.band_low + 1e-6 || cz - s / 2 >= options_.band_high)) continue;
    const int ix0 = std::max(cx0, static_cast<int>(std::floor((it.getX() - s / 2 - origin.x()) / res + 1e-6)));
    const int iy0 = std::max(cy0, static_cast<int>(std::floor((it.getY() - s / 2 - origin.y()) / res + 1e-6)));
    const int ix1 = std::min(cx1, static_cast<int>(std::ceil((it.getX() + s / 2 - origin.x()) / res - 1e-6)) - 1);
    const int iy1 = std::min(cy1, static_cast<int>(std::ceil((it.getY() + s / 2 - origin.y()) / res - 1e-6)) - 1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        Cell& c = grid_.cells[static_cast<size_t>(iy) * width + ix];
        if (occupied)
          c = Cell::kOccupied;
        else if (c == Cell::kUnknown)
          c = Cell::kFree;
      }
  }
  return grid_;
}

}  // namespace trolleybot::world_model
