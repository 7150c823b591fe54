#include "skills/free_space.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::skills {

VehicleGeometry vehicleGeometryOf(const RobotModel& robot, bool holding) {
  VehicleGeometry v = vehicleGeometryOf(robot.base);
  if (holding) {
    v.front_overhang = std::max(v.front_overhang, robot.gripper.offset + robot.gripper.load_length);
    v.width = std::max(v.width, robot.gripper.load_width);
  }
  return v;
}

namespace {

/// DistanceField's value at cell (x, y) — the distance to the nearest
/// blocked cell's centre less half a cell, as a float — found by searching
/// the cells around it ring by ring up to `cap` cells away (the grid's
/// outside is blocked), and `cap` cells' worth when none is that near: the
/// same number as the whole field's wherever it is below that, without
/// building one (what the control loop's own checks need). `nearest`, when
/// given, gets the offset of the blocked cell found nearest (untouched
/// when none is nearer than `cap`).
float localCellClearance(const OccupancyGrid2D& g, bool unknown_blocks, int x, int y, int cap,
                         std::pair<int, int>* nearest = nullptr) {
  auto blocked = [&](int cx, int cy) {
    if (cx < 0 || cy < 0 || cx >= g.width || cy >= g.height) return true;
    const Cell c = g.cells[static_cast<size_t>(cy) * g.width + cx];
    return c == Cell::kOccupied || (unknown_blocks && c == Cell::kUnknown);
  };
  int64_t best = static_cast<int64_t>(cap) * cap;
  for (int r = 0; r <= cap && static_cast<int64_t>(r) * r < best; ++r)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; dx += (std::abs(dy) == r ? 1 : 2 * r)) {
        if (!blocked(x + dx, y + dy)) continue;
        const int64_t d = static_cast<int64_t>(dx) * dx + static_cast<int64_t>(dy) * dy;
        if (d < best) {
          best = d;
          if (nearest) *nearest = {dx, dy};
        }
        if (r == 0) break;
      }
  const double d = std::sqrt(static_cast<double>(best)) * g.resolution;
  return static_cast<float>(std::max(0.0, d - 0.5 * g.resolution));
}

/// DistanceField::clearance(p) from localCellClearance (bilinear between the
/// four cell centres around p): exact below `cap` cells, at least that above.
double localClearance(const OccupancyGrid2D& g, bool unknown_blocks, const Vec2& p, int cap) {
  if (g.width == 0 || !std::isfinite(p.x()) || !std::isfinite(p.y())) return 0.0;
  const double res = g.resolution;
  const double gx = (p.x() - g.origin.x()) / res - 0.5, gy = (p.y() - g.origin.y()) / res - 0.5;
  const int cx = static_cast<int>(std::floor(gx + 0.5)), cy = static_cast<int>(std::floor(gy + 0.5));
  if (cx < 0 || cy < 0 || cx >= g.width || cy >= g.height) return 0.0;
  const Cell here = g.cells[static_cast<size_t>(cy) * g.width + cx];
  if (here == Cell::kOccupied || (unknown_blocks && here == Cell::kUnknown)) return 0.0;
  const int x0 = std::clamp(static_cast<int>(std::floor(gx)), 0, g.width - 1),
            y0 = std::clamp(static_cast<int>(std::floor(gy)), 0, g.height - 1);
  const int x1 = std::min(x0 + 1, g.width - 1), y1 = std::min(y0 + 1, g.height - 1);
  const double tx = std::clamp(gx - x0, 0.0, 1.0), ty = std::clamp(gy - y0, 0.0, 1.0);
  const double a = localCellClearance(g, unknown_blocks, x0, y0, cap),
               b = localCellClearance(g, unknown_blocks, x1, y0, cap),
               c = localCellClearance(g, unknown_blocks, x0, y1, cap),
               d = localCellClearance(g, unknown_blocks, x1, y1, cap);
  return (1 - ty) * ((1 - tx) * a + tx * b) + ty * ((1 - tx) * c + tx * d);
}

/// The blocked cell nearest p within `cap` cells (localCellClearance's
/// search from p's cell), and whether it is unknown (or outside the grid)
/// rather than occupied: what a blocked path reports.
std::optional<std::pair<Vec2, bool>> nearestBlockedCell(const OccupancyGrid2D& g, bool unknown_blocks, const Vec2& p,
                                                        int cap) {
  if (g.width == 0 || !std::isfinite(p.x()) || !std::isfinite(p.y())) return std::nullopt;
  const int x = static_cast<int>(std::floor((p.x() - g.origin.x()) / g.resolution)),
            y = static_cast<int>(std::floor((p.y() - g.origin.y()) / g.resolution));
  constexpr int kNone = std::numeric_limits<int>::min();
  std::pair<int, int> d{kNone, kNone};
  localCellClearance(g, unknown_blocks, x, y, cap, &d);
  if (d.first == kNone) return std::nullopt;
  const int cx = x + d.first, cy = y + d.second;
  const bool inside = cx >= 0 && cy >= 0 && cx < g.width && cy < g.height;
  return std::pair{g.center(cx, cy), !inside || g.cells[static_cast<size_t>(cy) * g.width + cx] == Cell::kUnknown};
}

}  // namespace

int64_t checkerWork(const OccupancyGrid2D& grid) {
  return 1 + static_cast<int64_t>(grid.width) * grid.height / kCellsPerWorkUnit;
}

FreeSpace::FreeSpace(const RobotModel& robot, const HybridAStarOptions& planning)
    : robot_(robot), planning_(planning) {}

const HybridAStar& FreeSpace::checker(const world_model::HybridMap& map, bool holding) const {
  if (!cached_ || cached_version_ != map.version || cached_layouts_ != map.layout_updates ||
      cached_holding_ != holding) {
    cached_ = std::make_unique<HybridAStar>(map.band, vehicleGeometryOf(robot_, holding), planning_);
    if (meter_) meter_->add(checkerWork(map.band));
    cached_version_ = map.version;
    cached_layouts_ = map.layout_updates;
    cached_holding_ = holding;
  }
  return *cached_;
}

double FreeSpace::clearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const {
  if (meter_) meter_->add(kQueryWork);
  return checker(map, holding).footprintClearance(pose);
}

double FreeSpace::bodyClearance(const world_model::HybridMap& map, const Pose2& pose, bool holding) const {
  // HybridAStar::bodyClearance's outline samples, each by a local search
  // (exact up to kLocalReach, at least that beyond).
  const VehicleGeometry v = vehicleGeometryOf(robot_, holding);
  const int cap = static_cast<int>(std::ceil(kLocalReach / map.band.resolution)) + 1;
  const double x0 = -v.rear_overhang, x1 = v.front_overhang, hw = v.width / 2;
  const Vec2 corners[4] = {{x0, -hw}, {x1, -hw}, {x1, hw}, {x0, hw}};
  double worst = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const Vec2 a = corners[k], b = corners[(k + 1) % 4];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.05)));
    for (int i = 0; i < n; ++i)
      worst =
          std::min(worst, localClearance(map.band, planning_.unknown_blocks, pose.transform(a + (b - a) * i / n), cap));
  }
  return worst;
}

std::optional<FreeSpace::Block> FreeSpace::pathBlocked(const world_model::HybridMap& map,
                                                       const std::vector<PathPose>& path, const Pose2& robot,
                                                       bool holding) const {
  if (path.empty()) return std::nullopt;
  // The covering circles against a local search just past their radius:
  // the same answer as the whole distance field's, without building one.
  const CoveringCircles circles = CoveringCircles::of(vehicleGeometryOf(robot_, holding));
  const int cap = static_cast<int>(std::ceil(circles.radius / map.band.resolution)) + 2;
  auto touches = [&](const Pose2& p, Block* b) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (double off : circles.offsets) {
      const Vec2 centre{p.x + off * c, p.y + off * s};
      const double gap = localClearance(map.band, planning_.unknown_blocks, centre, cap) - circles.radius;
      if (gap < 0.0) {
        b->circle = centre;
        b->overlap_m = -gap;
        if (const auto cell = nearestBlockedCell(map.band, planning_.unknown_blocks, centre, cap)) {
          b->obstacle = cell->first;
          b->unknown = cell->second;
        }
        return true;
      }
    }
    return false;
  };
  // From the path point nearest the robot on: a footprint that now touches
  // an obstacle (the margin is the planner's; touching is the check here).
  size_t nearest = 0;
  double best = 1e18;
  for (size_t i = 0; i < path.size(); ++i) {
    const double d = (path[i].pose.position() - robot.position()).squaredNorm();
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  Block b;
  for (size_t i = nearest + 3; i < path.size(); i += 2)
    if (touches(path[i].pose, &b)) {
      b.index = i;
      b.pose = path[i].pose;
      for (size_t j = nearest + 1; j <= i; ++j)
        b.ahead_m += (path[j].pose.position() - path[j - 1].pose.position()).norm();
      return b;
    }
  return std::nullopt;
}

Pose2 FreeSpace::poseWithMiddleAt(const Vec2& p, double yaw, bool holding) const {
  // The pose is of the rear axle: the footprint's middle is at p.
  const VehicleGeometry v = vehicleGeometryOf(robot_, holding);
  const double mid = 0.5 * (v.front_overhang - v.rear_overhang);
  return {p.x() - mid * std::cos(yaw), p.y() - mid * std::sin(yaw), yaw};
}

std::optional<Pose2> FreeSpace::freePoseNear(const world_model::HybridMap& map, const Vec2& target, double r_min,
                                             double r_max, bool holding, const std::optional<double>& heading) const {
  const double margin = planning_.clearance_margin;
  const double step = std::max(0.1, map.band.resolution * 2);
  for (double r = r_min; r <= r_max + 1e-9; r += step) {
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * r / step)));
    for (int k = 0; k < n; ++k) {
      // Alternate sides from angle 0 so that the order is symmetric.
      const int j = (k % 2 == 0) ? k / 2 : -(k + 1) / 2;
      const double a = 2 * M_PI * j / n;
      const Vec2 p = target + r * Vec2(std::cos(a), std::sin(a));
      const double yaw = heading ? *heading : std::atan2(target.y() - p.y(), target.x() - p.x());
      const Pose2 pose = poseWithMiddleAt(p, yaw, holding);
      if (clearance(map, pose, holding) >= margin) return pose;
    }
  }
  return std::nullopt;
}

namespace {

/// Every cell on a–b is known free on `grid` (sampled every half cell),
/// but for the last `end_slack` metres before b (a frontier point borders
/// unknown space), where only occupied cells block.
bool clearSight(const OccupancyGrid2D& grid, const Vec2& a, const Vec2& b, double end_slack) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * grid.resolution))));
  for (int i = 0; i <= n; ++i) {
    const double s = static_cast<double>(i) / n;
    const Cell c = grid.at(a + (b - a) * s);
    if (c == Cell::kOccupied || (c == Cell::kUnknown && (1.0 - s) * len > end_slack)) return false;
  }
  return true;
}

}  // namespace

std::optional<Pose2> FreeSpace::viewpointNear(const world_model::HybridMap& map, const Vec2& target, const Vec2& from,
                                              double r_min, double r_max, bool holding) const {
  const double margin = planning_.clearance_margin;
  const double step = std::max(0.1, map.band.resolution * 2);
  std::optional<Pose2> best;
  int best_open = -1;
  double best_dist = 0.0;
  for (double r = r_min; r <= r_max + 1e-9; r += step) {
    const int n = std::max(8, static_cast<int>(std::ceil(2 * M_PI * r / step)));
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      const Vec2 p = target + r * Vec2(std::cos(a), std::sin(a));
      if (map.band.at(p) != Cell::kFree) continue;
      const Pose2 pose = poseWithMiddleAt(p, std::atan2(target.y() - p.y(), target.x() - p.x()), holding);
      const double c = clearance(map, pose, holding);
      if (c < margin) continue;
      const int open = static_cast<int>(std::floor(std::min(c, 0.6) / 0.1 + 1e-9));
      const double dist = (p - from).norm();
      if (open < best_open || (open == best_open && dist >= best_dist)) continue;
      if (!clearSight(map.band, p, target, 0.3)) continue;
      best = pose;
      best_open = open;
      best_dist = dist;
    }
  }
  return best;
}

}  // namespace trolleybot::skills
