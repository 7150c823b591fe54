#include "world_model/hybrid_mapper.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <set>
#include <sstream>

#include "common/errors.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/obstacle_layer.h"
#include "world_model/occupancy_layers.h"
#include "world_model/occupancy_map.h"
#include "world_model/room_segmentation.h"

namespace trolleybot::world_model {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

namespace {

/// The diagonal of the points' bounding box.
double extentOf(const std::vector<Vec2>& cells) {
  if (cells.size() < 2) return 0.0;
  Vec2 lo = cells[0], hi = cells[0];
  for (const Vec2& c : cells) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  return (hi - lo).norm();
}

}  // namespace

double Frontier::length() const { return extentOf(cells); }

double HybridMap::clearance(const Vec2& p, double max_range) const {
  double best = clearanceTo(obstacle_layer, p, max_range);
  if (best <= 0.0) return 0.0;
  // Occupied wall cells, each a square of the grid's resolution.
  const OccupancyGrid2D& g = walls;
  if (g.width == 0 || g.height == 0) return best;
  const double res = g.resolution;
  const int cx = static_cast<int>(std::floor((p.x() - g.origin.x()) / res));
  const int cy = static_cast<int>(std::floor((p.y() - g.origin.y()) / res));
  const int r = static_cast<int>(std::ceil(best / res)) + 1;
  for (int y = std::max(0, cy - r); y <= std::min(g.height - 1, cy + r); ++y)
    for (int x = std::max(0, cx - r); x <= std::min(g.width - 1, cx + r); ++x) {
      if (g.cells[static_cast<size_t>(y) * g.width + x] != Cell::kOccupied) continue;
      const Vec2 lo = g.origin + Vec2(x * res, y * res);
      const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - lo.x() - res});
      const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - lo.y() - res});
      best = std::min(best, std::hypot(dx, dy));
    }
  return best;
}

int HybridMap::roomAt(const Vec2& p) const {
  int ix = 0, iy = 0;
  if (room_label.empty() || !walls.cellOf(p, &ix, &iy)) return 0;
  return room_label[static_cast<size_t>(iy) * walls.width + ix];
}

const MapRoom* HybridMap::room(int id) const {
  for (const MapRoom& r : rooms)
    if (r.id == id) return &r;
  return nullptr;
}

int maskSelf(Scan* scan, const RobotModel& robot, bool holding, double margin, double body_margin) {
  // Boxes in the sensor frame: the body, and the load ahead of the gripper.
  const double lx = robot.lidar.x;
  const RobotBase& b = robot.base;
  struct Box {
    double x0, x1, y0, y1, top;
  };
  std::vector<Box> boxes{{-b.rear_overhang - lx - body_margin, b.front_overhang - lx + body_margin,
                          -b.width / 2 - body_margin, b.width / 2 + body_margin, b.body_height + body_margin}};
  if (holding) {
    const GripperModel& g = robot.gripper;
    boxes.push_back({g.offset - lx - margin, g.offset + g.load_length - lx + margin, -g.load_width / 2 - margin,
                     g.load_width / 2 + margin, g.load_height + margin});
  }
  int masked = 0;
  const float h = static_cast<float>(scan->sensor_height);
  for (size_t i = 0; i < scan->points.size(); ++i) {
    const Eigen::Vector3f& p = scan->points[i];
    if (!(scan->range[i] > 0.0f) || !p.allFinite()) continue;
    for (const Box& box : boxes) {
      if (p.x() >= box.x0 && p.x() <= box.x1 && p.y() >= box.y0 && p.y() <= box.y1 && p.z() + h <= box.top) {
        scan->points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
        scan->range[i] = 0.0f;
        ++masked;
        break;
      }
    }
  }
  return masked;
}

bool inCameraView(const RobotModel& robot, const Pose2& base, const Vec2& p) {
  const Vec2 origin = base.transform({robot.gripper.offset, 0.0});
  const Vec2 rel = p - origin;
  const double d = rel.norm();
  if (d > robot.camera.range || d < 1e-9) return false;
  return std::abs(wrapAngle(std::atan2(rel.y(), rel.x()) - base.yaw)) <= robot.camera.horizontal_fov / 2;
}

/// What the room layout remembers from one update to the next (ids, the
/// rooms frozen, their sizes), on the grid of `label_origin` / `label_width`.
struct LayoutMemory {
  explicit LayoutMemory(const WallLayoutOptions& o) : wall_layout(o) {}
  Vec2 label_origin{0, 0};
  int label_width = 0, label_height = 0;
  std::vector<int32_t> labels;
  std::map<int, int> previous_cells;  ///< room id -> cells at the last update
  std::set<int> frozen;
  int next_room_id = 1;
  WallLayout wall_layout;
};

/// One layout update off the mapper: its input (the grids and obstacle
/// layer in `map`, the near-seen cells, the robot's base), the memory it
/// updates, and its output (`map`'s room_label, rooms, wall segments,
/// frontiers). A function of its input and memory only.
struct LayoutJob {
  explicit LayoutJob(LayoutMemory m) : mem(std::move(m)) {}
  HybridMap map;
  std::vector<uint8_t> near;
  Vec2 base{0, 0};
  LayoutMemory mem;
  double layout_ms = 0.0, frontiers_ms = 0.0;
};

struct HybridMapper::Impl {
  Impl(const WorldModelOptions& o)
      : segmenter(o.segmentation),
        layers(o.occupancy),
        extractor(o.proposals),
        tracker(0.5),
        obstacle_layer(o.obstacles),
        mem(o.wall_layout) {}
  CloudSegmenter segmenter;
  OccupancyLayers layers;
  ObjectProposalExtractor extractor;
  ProposalTracker tracker;
  ObstacleLayer obstacle_layer;
  int since_prune = 0;
  LayoutMemory mem;
  int since_layout = 0;
  Vec2 last_base{0, 0};  ///< the robot's rear axle at the last scan (frontiers: the free space it is in)
  /// The published labels' grid (map_.room_label): the memory's while no
  /// layout runs on the worker, the last applied one's meanwhile.
  Vec2 pub_origin{0, 0};
  int pub_width = 0, pub_height = 0;
  /// The layout on the worker thread (mapper.layout_thread) and the scan
  /// count at which it is applied.
  std::future<LayoutJob> pending;
  int apply_at = 0;
};

HybridMapper::HybridMapper(const WorldModelOptions& options, const RobotModel& robot)
    : options_(options), robot_(robot) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("world_model options", why);
  if (!robot_.isValid(&why)) throw InputError("robot options", why);
  impl_ = std::make_unique<Impl>(options_);
}

HybridMapper::~HybridMapper() = default;
HybridMapper::HybridMapper(HybridMapper&&) noexcept = default;
HybridMapper& HybridMapper::operator=(HybridMapper&&) noexcept = default;

const HybridMap& HybridMapper::update(const Scan& input, bool holding) { return integrate(prepare(input, holding)); }

PreparedScan HybridMapper::prepare(const Scan& input, bool holding) const {
  PreparedScan p;
  p.holding = holding;
  const auto t0 = std::chrono::steady_clock::now();
  if (input.points.empty() || input.points.size() != input.range.size() || !input.sensor_pose.isFinite() ||
      !std::isfinite(input.sensor_height))
    return p;
  p.valid = true;
  p.scan = input;
  p.times.masked_points =
      maskSelf(&p.scan, robot_, holding, options_.mapper.self_mask_margin, options_.mapper.body_mask_margin);
  p.times.mask_ms = msSince(t0);

  auto t = std::chrono::steady_clock::now();
  p.segmented = impl_->segmenter.segment(p.scan);
  p.times.segmentation_ms = msSince(t);
  p.times.env_points = static_cast<int>(p.segmented.env.size());

  t = std::chrono::steady_clock::now();
  p.objects = impl_->extractor.extract(p.scan, p.segmented);
  p.times.polygons = static_cast<int>(p.objects.proposals.size() + p.objects.obstacles.size());
  p.times.objects_ms = msSince(t);
  return p;
}

const HybridMap& HybridMapper::integrate(PreparedScan p) {
  times_ = p.times;
  if (!p.valid) {
    ++warnings_;
    return map_;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Scan& scan = p.scan;
  const SegmentedScan& seg = p.segmented;
  const bool holding = p.holding;
  warnings_ += static_cast<int>(seg.warnings.size());

  auto t = std::chrono::steady_clock::now();
  if (!impl_->layers.insert(scan, seg)) ++warnings_;
  // The robot stands where it is: its own cells are free.
  const Pose2 base = scan.sensor_pose.compose({-robot_.lidar.x, 0.0, 0.0});
  impl_->layers.clearArea(transformPolygon(base, robot_.base.footprint()));
  impl_->last_base = base.position();
  times_.occupancy_ms = msSince(t);

  t = std::chrono::steady_clock::now();
  ObjectExtraction& objects = p.objects;
  // Proposals in the camera's view are the camera's to judge (paper
  // Sec. III-C) — unless a held trolley blocks its view.
  ObjectExtraction tracked;
  // Footprints for the obstacle layer: the obstacles, and the proposals
  // left to the camera (obstacles unless they lie on a trolley candidate).
  // (Traced outlines of the clusters' cells instead of hulls were tried:
  // office seed 1, precision 0.81 and recall 0.78 against 0.82 / 0.85.)
  std::vector<Polygon2> outlines;
  for (const ObjectCandidate& c : objects.obstacles) outlines.push_back(c.shape.footprint);
  for (ObjectCandidate& c : objects.proposals) {
    if (!holding && inCameraView(robot_, base, c.shape.centroid.head<2>())) {
      outlines.push_back(c.shape.footprint);
      continue;
    }
    tracked.proposals.push_back(std::move(c));
  }
  const std::vector<int> ids = impl_->tracker.update(tracked, scan.stamp);
  map_.obstacles.clear();
  for (const ObjectCandidate& c : objects.obstacles) map_.obstacles.push_back(c.shape.footprint);
  times_.objects_ms += msSince(t);

  ++map_.scans;
  ++map_.version;
  map_.stamp = scan.stamp;
  // The layout every layout_every-th scan: here, or on the worker thread
  // (mapper.layout_thread) and applied layout_lag scans later — a fixed
  // number of scans, never however long the thread took. The first one
  // here: a mission starts with frontiers.
  Impl& m = *impl_;
  const bool due = ++m.since_layout >= options_.mapper.layout_every || map_.layout_updates == 0;
  const bool apply = m.pending.valid() && (map_.scans >= m.apply_at || due);
  if (apply) applyLayout();
  if (due && options_.mapper.layout_thread && map_.layout_updates > 0)
    launchLayout();
  else if (due)
    updateLayout();
  else if (!apply)
    refreshMap();
  t = std::chrono::steady_clock::now();
  updateObstacleLayer(scan, base, tracked, ids, outlines);  // reads the walls layer just refreshed
  times_.obstacles_ms = msSince(t);
  times_.total_ms = p.times.mask_ms + p.times.segmentation_ms + p.times.objects_ms + msSince(t0);
  return map_;
}

void HybridMapper::updateObstacleLayer(const Scan& scan, const Pose2& base, const ObjectExtraction& tracked,
                                       const std::vector<int>& ids, const std::vector<Polygon2>& outlines) {
  Impl& m = *impl_;
  // The scan's obstacles, the proposals left to the camera and those it
  // rejected; not the parts of a trolley candidate (they lie on a pending
  // or confirmed proposal: a trolley seen in part fails Eq. 4).
  std::vector<Polygon2> footprints;
  const std::vector<TrackedProposal>& tracks = m.tracker.tracks();
  auto onCandidate = [&](const Vec2& c) {
    for (const TrackedProposal& t : tracks)
      if (t.state != ProposalState::kRejected && (t.centroid - c).norm() < kCandidateRadius) return true;
    return false;
  };
  // Wall residue (non-architectural returns at a wall, a door jamb, a
  // corner) is no obstacle: a footprint whose vertices all lie within
  // wall_distance of an occupied cell of the walls layer is dropped. A
  // cabinet against a wall keeps its front.
  const OccupancyGrid2D& g = map_.walls;
  const int reach = static_cast<int>(std::ceil(options_.obstacles.wall_distance / g.resolution));
  auto nearWall = [&](const Vec2& v) {
    int cx = 0, cy = 0;
    if (!g.cellOf(v, &cx, &cy)) return false;
    for (int y = std::max(0, cy - reach); y <= std::min(g.height - 1, cy + reach); ++y)
      for (int x = std::max(0, cx - reach); x <= std::min(g.width - 1, cx + reach); ++x)
        if (g.cells[static_cast<size_t>(y) * g.width + x] == Cell::kOccupied &&
            (g.center(x, y) - v).norm() <= options_.obstacles.wall_distance + 0.5 * g.resolution)
          return true;
    return false;
  };
  for (const Polygon2& f : outlines) {
    Vec2 c{0, 0};
    for (const Vec2& v : f) c += v;
    if (f.empty() || onCandidate(c / static_cast<double>(f.size()))) continue;
    if (reach > 0 && std::all_of(f.begin(), f.end(), nearWall)) continue;
    footprints.push_back(f);
  }
  for (size_t i = 0; i < ids.size() && i < tracked.proposals.size(); ++i)
    for (const TrackedProposal& t : tracks)
      if (t.id == ids[i] && t.state == ProposalState::kRejected)
        footprints.push_back(tracked.proposals[i].shape.footprint);
  m.obstacle_layer.insert(footprints, scan.stamp);
  // Pockets of an obstacle's hull that the band layer never saw free join it.
  const OccupancyGrid2D& band = map_.band;
  m.obstacle_layer.fillPockets([&](const Polygon2& pocket) {
    Vec2 lo = pocket.front(), hi = pocket.front();
    for (const Vec2& v : pocket) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const double res = band.resolution;
    const int x0 = static_cast<int>(std::floor((lo.x() - band.origin.x()) / res));
    const int y0 = static_cast<int>(std::floor((lo.y() - band.origin.y()) / res));
    const int x1 = static_cast<int>(std::floor((hi.x() - band.origin.x()) / res));
    const int y1 = static_cast<int>(std::floor((hi.y() - band.origin.y()) / res));
    int inside = 0, free = 0;
    for (int y = std::max(0, y0); y <= std::min(band.height - 1, y1); ++y)
      for (int x = std::max(0, x0); x <= std::min(band.width - 1, x1); ++x) {
        if (!pointInPolygon(pocket, band.center(x, y))) continue;
        ++inside;
        free += band.cells[static_cast<size_t>(y) * band.width + x] == Cell::kFree;
      }
    return inside ? static_cast<double>(free) / inside : 0.0;
  });
  // The robot stands where it is.
  m.obstacle_layer.subtract(transformPolygon(base, robot_.base.footprint()));
  if (++m.since_prune >= options_.obstacles.prune_every) {
    m.since_prune = 0;
    const ScanToMap to_map(scan);
    std::vector<Vec2> xy;
    std::vector<double> z;
    xy.reserve(scan.points.size());
    z.reserve(scan.points.size());
    for (size_t i = 0; i < scan.points.size(); ++i) {
      const Eigen::Vector3f& p = scan.points[i];
      if (!(scan.range[i] > 0.0f) || !p.allFinite()) continue;
      const Eigen::Vector3d q = to_map(p);
      xy.emplace_back(q.x(), q.y());
      z.push_back(q.z());
    }
    m.obstacle_layer.prune(scanFreeSpace(scan.sensor_pose.position(), xy, z, options_.occupancy.band_low,
                                         options_.occupancy.band_high, options_.obstacles.prune_range,
                                         options_.obstacles.prune_bins));
  }
  map_.obstacle_layer = m.obstacle_layer.obstacles();
}

namespace {

/// Moves `labels`, on the grid at `origin` of `width` x `height` cells,
/// onto the grid of `g` (grown: same resolution, cells aligned).
void moveLabels(const OccupancyGrid2D& g, std::vector<int32_t>* labels, Vec2* origin, int* width, int* height) {
  if (*width == g.width && *height == g.height && (*origin - g.origin).norm() <= 1e-9) return;
  std::vector<int32_t> moved(static_cast<size_t>(g.width) * g.height, 0);
  const double res = g.resolution;
  const int dx = static_cast<int>(std::lround((origin->x() - g.origin.x()) / res));
  const int dy = static_cast<int>(std::lround((origin->y() - g.origin.y()) / res));
  for (int y = 0; y < *height; ++y)
    for (int x = 0; x < *width; ++x) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
      moved[static_cast<size_t>(ny) * g.width + nx] = (*labels)[static_cast<size_t>(y) * *width + x];
    }
  labels->swap(moved);
  *origin = g.origin;
  *width = g.width;
  *height = g.height;
}

/// Per room id (labels `label` on the grid `g`, ids below `ids`): its cells
/// with a 4-neighbour in an unknown piece larger than furniture (a
/// connected unknown region over `rooms_.max_furniture_area` or
/// `max_furniture_extent`, or touching the box [bx0, bx1] x [by0, by1]).
std::vector<int> unknownEdgeCells(const OccupancyGrid2D& g, const std::vector<int32_t>& label, int bx0, int by0,
                                  int bx1, int by1, size_t ids, const RoomSegmentationOptions& rooms) {
  std::vector<int> edge(ids, 0);
  if (bx1 < bx0 || by1 < by0) return edge;
  const int bw = bx1 - bx0 + 1, bh = by1 - by0 + 1;
  cv::Mat unknown(bh, bw, CV_8U);
  for (int y = 0; y < bh; ++y)
    for (int x = 0; x < bw; ++x)
      unknown.at<uint8_t>(y, x) = g.cells[static_cast<size_t>(y + by0) * g.width + x + bx0] == Cell::kUnknown ? 255 : 0;
  cv::Mat comp, stats, centroids;
  const int n = cv::connectedComponentsWithStats(unknown, comp, stats, centroids, 4, CV_32S);
  std::vector<uint8_t> large(n, 0);
  const double res = g.resolution;
  for (int k = 1; k < n; ++k) {
    const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    const bool border = x == 0 || y == 0 || x + w == bw || y + h == bh;
    large[k] = !furnitureSized(stats.at<int>(k, cv::CC_STAT_AREA), w, h, border, res, rooms);
  }
  for (int y = 0; y < bh; ++y)
    for (int x = 0; x < bw; ++x) {
      const int id = label[static_cast<size_t>(y + by0) * g.width + x + bx0];
      if (id <= 0 || static_cast<size_t>(id) >= ids) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        const bool outside = nx < 0 || ny < 0 || nx >= bw || ny >= bh;
        if (outside || large[comp.at<int>(ny, nx)]) {  // beyond the box: unknown
          ++edge[id];
          break;
        }
      }
    }
  return edge;
}

void computeFrontiers(const WorldModelOptions& o, const std::vector<uint8_t>& near, const Vec2& base, HybridMap* map) {
  HybridMap& map_ = *map;
  map_.frontiers.clear();
  const OccupancyGrid2D& g = map_.band;
  if (g.width <= 0 || g.height <= 0) return;
  const double res = g.resolution;
  const int k = std::max(1, static_cast<int>(std::lround(o.frontiers.min_unknown_width / res)));
  const int pad = k + 1;
  // Unknown cells, the outside of the grid counted unknown — and for an
  // object search (near_only) free cells seen only from far.
  const bool near_only = o.frontiers.near_only && near.size() == g.cells.size();
  // So are obstacles (occupied in the band, not walls) seen only from far: a
  // trolley in a corner seen from 4.5 m was too thin for a proposal and
  // became an obstacle that no frontier led to (held-out office seed 7).
  const bool walls_known = map_.walls.cells.size() == g.cells.size();
  auto unexplored = [&](size_t i) {
    if (g.cells[i] == Cell::kUnknown) return true;
    if (!near_only || near[i]) return false;
    return g.cells[i] == Cell::kFree ||
           (g.cells[i] == Cell::kOccupied && walls_known && map_.walls.cells[i] != Cell::kOccupied);
  };
  // Only the box of the known cells matters: outside it everything is
  // unknown and joined to the outside, as the padding is (the opening, the
  // components and the growing below give the same inside the box as on the
  // whole grid). A growing map is mostly unknown margin.
  int bx0 = 0, by0 = 0, bx1 = -1, by1 = -1;
  cellBox(
      g, [](Cell c) { return c != Cell::kUnknown; }, &bx0, &by0, &bx1, &by1);
  if (bx1 < 0) return;  // nothing known
  const int bw = bx1 - bx0 + 1, bh = by1 - by0 + 1;
  std::vector<uint8_t> unseen_wall;
  if (o.frontiers.close_unseen_wall_gaps && walls_known) unseen_wall = unseenWallGaps(map_.walls, o.rooms);
  // The unknown insides of the obstacle layer's polygons (box cells).
  std::vector<uint8_t> solid;
  if (o.frontiers.obstacle_insides_known) {
    solid.assign(static_cast<size_t>(bw) * bh, 0);
    for (const MapObstacle& ob : map_.obstacle_layer) {
      const int x0 = std::max(bx0, static_cast<int>(std::floor((ob.lo.x() - g.origin.x()) / res)));
      const int y0 = std::max(by0, static_cast<int>(std::floor((ob.lo.y() - g.origin.y()) / res)));
      const int x1 = std::min(bx1, static_cast<int>(std::floor((ob.hi.x() - g.origin.x()) / res)));
      const int y1 = std::min(by1, static_cast<int>(std::floor((ob.hi.y() - g.origin.y()) / res)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          if (g.cells[static_cast<size_t>(y) * g.width + x] == Cell::kUnknown &&
              pointInPolygon(ob.polygon, g.center(x, y)))
            solid[static_cast<size_t>(y - by0) * bw + (x - bx0)] = 1;
    }
  }
  cv::Mat unknown(bh + 2 * pad, bw + 2 * pad, CV_8U, cv::Scalar(255));
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      const bool inside_solid = !solid.empty() && solid[static_cast<size_t>(y - by0) * bw + (x - bx0)];
      unknown.at<uint8_t>(y - by0 + pad, x - bx0 + pad) =
          unexplored(i) && !inside_solid && (unseen_wall.empty() || !unseen_wall[i]) ? 255 : 0;
    }
  cv::Mat opened = unknown.clone();  // not a view: `unknown` is read below
  if (k > 1) {
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
    cv::morphologyEx(unknown, opened, cv::MORPH_OPEN, disc);
  }
  // Keep the unknown space that reaches the outside, and enclosed pockets
  // large enough to be part of a room (a small one is a shadow or the
  // inside of a solid thing).
  cv::Mat components, stats, centroids;
  const int nc = cv::connectedComponentsWithStats(opened, components, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> open_component(nc, 0);
  const int min_pocket = static_cast<int>(std::ceil(o.frontiers.min_pocket_area / (res * res)));
  for (int i = 1; i < nc; ++i) open_component[i] = stats.at<int>(i, cv::CC_STAT_AREA) >= min_pocket;
  for (int x = 0; x < components.cols; ++x) {
    open_component[components.at<int>(0, x)] = 1;
    open_component[components.at<int>(components.rows - 1, x)] = 1;
  }
  for (int y = 0; y < components.rows; ++y) {
    open_component[components.at<int>(y, 0)] = 1;
    open_component[components.at<int>(y, components.cols - 1)] = 1;
  }
  open_component[0] = 0;  // the background (not unknown)
  // The kept space grown back by two cells onto the unknown cells: the
  // opening also trims the staircase of a diagonal boundary, which is where
  // the free cells touch the unknown.
  cv::Mat kept(opened.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < kept.rows; ++y)
    for (int x = 0; x < kept.cols; ++x)
      if (opened.at<uint8_t>(y, x) && open_component[components.at<int>(y, x)]) kept.at<uint8_t>(y, x) = 255;
  cv::dilate(kept, kept, cv::Mat(), cv::Point(-1, -1), 2);
  auto explorable = [&](int x, int y) {  // grid coordinates
    const int ux = x - bx0 + pad, uy = y - by0 + pad;
    return kept.at<uint8_t>(uy, ux) != 0 && unknown.at<uint8_t>(uy, ux) != 0;
  };
  auto cell = [&](int x, int y) {
    return x < 0 || y < 0 || x >= g.width || y >= g.height ? Cell::kUnknown
                                                           : g.cells[static_cast<size_t>(y) * g.width + x];
  };
  // Only the free space connected to the robot (4-neighbours): a ray that
  // leaked through a gap in a wall leaves free cells outside that no robot
  // can reach, and no frontier.
  std::vector<uint8_t> reach(g.cells.size(), 0);
  {
    int rx = 0, ry = 0;
    std::vector<int> stack;
    if (g.cellOf(base, &rx, &ry) && cell(rx, ry) == Cell::kFree) {
      stack.push_back(ry * g.width + rx);
      reach[stack.back()] = 1;
    }
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % g.width, y = i / g.width;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
        const int j = ny * g.width + nx;
        if (!reach[j] && g.cells[j] == Cell::kFree) {
          reach[j] = 1;
          stack.push_back(j);
        }
      }
    }
  }
  std::vector<uint8_t> mark(g.cells.size(), 0);
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      if (cell(x, y) != Cell::kFree || !reach[i] || unexplored(i)) continue;
      // (Most free cells border nothing explorable: that test first.)
      if (!(explorable(x - 1, y) || explorable(x + 1, y) || explorable(x, y - 1) || explorable(x, y + 1))) continue;
      bool near_occupied = false;
      for (int dy = -1; dy <= 1 && !near_occupied; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (cell(x + dx, y + dy) == Cell::kOccupied) {
            near_occupied = true;
            break;
          }
      if (!near_occupied) mark[static_cast<size_t>(y) * g.width + x] = 1;
    }
  // 8-connected clusters, in scan order (deterministic); shorter than
  // min_length end to end: dropped.
  const int min_cells = std::max(1, static_cast<int>(std::ceil(o.frontiers.min_length / res)));
  std::vector<FrontierCluster> found = clusterMarkedCells(std::move(mark), g, min_cells);
  found.erase(
      std::remove_if(found.begin(), found.end(),
                     [&](const FrontierCluster& c) { return extentOf(c.cells) + res < o.frontiers.min_length; }),
      found.end());
  const std::vector<FrontierCluster> clusters = splitFrontiers(found, o.frontiers.split_length);
  for (const FrontierCluster& c : clusters) {
    Frontier f;
    f.cells = c.cells;
    f.target = c.centroid;
    f.room = map_.roomAt(f.target);
    map_.frontiers.push_back(std::move(f));
  }
}

/// One layout update (paper Sec. III-B) on the grids and obstacle layer of
/// `map`: its room labels, rooms (ids from `mem`, frozen rooms kept), wall
/// segments and frontiers, `mem` updated. Reads nothing else: it may run on
/// another thread.
void runLayout(const WorldModelOptions& o, const std::vector<uint8_t>& near, const Vec2& base, LayoutMemory* mem,
               HybridMap* map, double* layout_ms, double* frontiers_ms) {
  const auto t0 = std::chrono::steady_clock::now();
  LayoutMemory& m = *mem;
  HybridMap& map_ = *map;
  const OccupancyGrid2D& g = map_.walls;
  const size_t n = g.cells.size();
  // Labels exist only on free cells, inside the box of the known ones: the
  // passes below run over that box (in row order, as over the whole grid).
  int bx0 = 0, by0 = 0, bx1 = -1, by1 = -1;
  cellBox(
      g, [](Cell c) { return c != Cell::kUnknown; }, &bx0, &by0, &bx1, &by1);
  auto forBox = [&](auto&& f) {
    for (int y = by0; y <= by1; ++y) {
      const size_t row = static_cast<size_t>(y) * g.width;
      for (size_t i = row + bx0; i <= row + static_cast<size_t>(bx1); ++i) f(i);
    }
  };
  const RoomSegmentation seg = segmentRoomsCoarse(g, o.mapper.layout_coarsening, o.rooms);
  // Per-id tables (ids below next_room_id, segments 1..seg.rooms) instead of
  // maps: this runs over every cell of the grid.
  const size_t ids = static_cast<size_t>(m.next_room_id) + static_cast<size_t>(seg.rooms) + 1;
  std::vector<uint8_t> frozen(ids, 0);
  for (int id : m.frozen)
    if (id > 0 && static_cast<size_t>(id) < ids) frozen[id] = 1;
  auto is_frozen = [&](int id) { return id > 0 && static_cast<size_t>(id) < ids && frozen[id]; };
  std::vector<int32_t> out(n, 0);
  // Frozen rooms keep their cells.
  forBox([&](size_t i) {
    if (is_frozen(m.labels[i])) out[i] = m.labels[i];
  });
  // Overlaps of the new segments' unfrozen cells with the old rooms.
  std::vector<int> seg_cells(seg.rooms + 1, 0);
  std::map<std::pair<int, int>, int> overlap;  // (segment, old id) -> cells, from the runs below
  std::vector<int> old_cells(ids, 0);
  {
    // Runs of equal (segment, old) pairs along rows are counted at once.
    int run_s = 0, run_old = 0, run = 0;
    auto flush = [&] {
      if (run > 0 && run_s > 0 && run_old != 0) overlap[{run_s, run_old}] += run;
      run = 0;
    };
    forBox([&](size_t i) {
      const int s = seg.label[i], old = m.labels[i];
      if (old > 0 && static_cast<size_t>(old) < ids) ++old_cells[old];
      int key_old = 0;
      if (s > 0) {
        if (out[i] > 0) {
          key_old = -out[i];  // negative: a frozen room
        } else {
          ++seg_cells[s];
          key_old = old > 0 ? old : 0;
        }
      }
      if (s != run_s || key_old != run_old) {
        flush();
        run_s = s;
        run_old = key_old;
      }
      ++run;
    });
    flush();
  }
  const int min_cells = static_cast<int>(std::ceil(o.rooms.min_room_area / (g.resolution * g.resolution)));
  std::vector<int> id_of(seg.rooms + 1, 0);
  struct Match {
    int count, segment, old;
  };
  std::vector<Match> matches;
  for (const auto& [key, count] : overlap)
    if (key.second > 0 && !is_frozen(key.second)) matches.push_back({count, key.first, key.second});
  std::sort(matches.begin(), matches.end(), [](const Match& a, const Match& b) {
    return a.count != b.count ? a.count > b.count : std::tie(a.segment, a.old) < std::tie(b.segment, b.old);
  });
  std::vector<uint8_t> used(ids, 0);
  for (const Match& mt : matches) {
    if (id_of[mt.segment] != 0 || used[mt.old]) continue;
    if (3 * mt.count < std::min(seg_cells[mt.segment], old_cells[mt.old])) continue;
    id_of[mt.segment] = mt.old;
    used[mt.old] = 1;
  }
  for (int s = 1; s <= seg.rooms; ++s)
    if (id_of[s] == 0 && seg_cells[s] >= min_cells) id_of[s] = m.next_room_id++;
  forBox([&](size_t i) {
    if (out[i] == 0 && seg.label[i] > 0) out[i] = id_of[seg.label[i]];
  });
  // Too small to be a room (free cells in a wall's gaps, behind furniture,
  // cut off from every room): dropped.
  const size_t top = static_cast<size_t>(m.next_room_id) + 1;
  std::vector<int> cells_of(std::max(top, ids), 0);
  forBox([&](size_t i) {
    if (out[i] > 0) ++cells_of[out[i]];
  });
  forBox([&](size_t i) {
    if (out[i] > 0 && cells_of[out[i]] < min_cells && !is_frozen(out[i])) out[i] = 0;
  });
  // The segmented cells left without a room that touch an unfrozen room
  // join it (4-neighbours, breadth first from the rooms' cells in row
  // order): what is left of a segment that is mostly a frozen room — the
  // cells of its door line, the corridor's when the room froze and the
  // room's segment's now — was dropped and left a gap between the frozen
  // room and its neighbours (no shared border: a corridor counted as a
  // room).
  {
    auto open = [&](int x, int y) {
      if (x < bx0 || y < by0 || x > bx1 || y > by1) return false;
      const size_t j = static_cast<size_t>(y) * g.width + x;
      return out[j] == 0 && seg.label[j] > 0;
    };
    std::vector<size_t> queue;
    forBox([&](size_t i) {
      if (out[i] <= 0 || is_frozen(out[i])) return;
      const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
      if (open(x + 1, y) || open(x - 1, y) || open(x, y + 1) || open(x, y - 1)) queue.push_back(i);
    });
    for (size_t head = 0; head < queue.size(); ++head) {
      const size_t i = queue[head];
      const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        if (!open(x + dx, y + dy)) continue;
        const size_t j = static_cast<size_t>(y + dy) * g.width + (x + dx);
        out[j] = out[i];
        ++cells_of[out[j]];
        queue.push_back(j);
      }
    }
  }
  m.labels = out;
  map_.room_label = out;

  // Rooms: cells, centroids, neighbours (a shared border of at least
  // rooms.min_shared_border), the paper's label.
  std::vector<MapRoom> rooms(cells_of.size());
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const int a = out[static_cast<size_t>(y) * g.width + x];
      if (a <= 0) continue;
      MapRoom& r = rooms[a];
      r.id = a;
      ++r.cells;
      r.centroid += g.center(x, y);
    }
  // Two frozen rooms keep the cells they froze with: a door's line may be
  // in neither. The border is counted across up to two free cells without a
  // room (each side's cells grown into them, breadth first, two steps).
  std::vector<int32_t> bridged = out;
  {
    // Only the rooms' cells beside a free cell without a room can grow.
    auto growsInto = [&](int x, int y) {
      if (x < bx0 || y < by0 || x > bx1 || y > by1) return false;
      const size_t j = static_cast<size_t>(y) * g.width + x;
      return bridged[j] == 0 && g.cells[j] == Cell::kFree;
    };
    std::vector<size_t> front, next;
    forBox([&](size_t i) {
      if (bridged[i] <= 0) return;
      const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
      if (growsInto(x + 1, y) || growsInto(x - 1, y) || growsInto(x, y + 1) || growsInto(x, y - 1)) front.push_back(i);
    });
    for (int step = 0; step < 2 && !front.empty(); ++step) {
      next.clear();
      for (size_t i : front) {
        const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
        for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
          const int nx = x + dx, ny = y + dy;
          if (!growsInto(nx, ny)) continue;
          const size_t j = static_cast<size_t>(ny) * g.width + nx;
          bridged[j] = bridged[i];
          next.push_back(j);
        }
      }
      front.swap(next);
    }
  }
  const std::vector<int> neighbours =
      bx1 >= bx0 ? roomNeighbourCounts(bridged.data(), g.width, bx0, by0, bx1, by1, static_cast<int>(rooms.size()) - 1,
                                       o.rooms.min_shared_border / g.resolution)
                 : std::vector<int>(rooms.size(), 0);
  map_.rooms.clear();
  for (size_t id = 1; id < rooms.size(); ++id) {
    MapRoom& r = rooms[id];
    if (r.cells == 0) continue;
    r.centroid /= static_cast<double>(r.cells);
    r.neighbours = neighbours[id];
    r.corridor = r.neighbours > o.rooms.corridor_min_neighbours;
    map_.rooms.push_back(r);
  }
  // The layout's geometry: room polygons from the cells, wall segments from
  // the walls layer.
  std::vector<int> room_ids;
  for (const MapRoom& r : map_.rooms) room_ids.push_back(r.id);
  std::vector<Polygon2> outlines = roomPolygons(g, out, room_ids, g.resolution);
  for (size_t k = 0; k < map_.rooms.size(); ++k) map_.rooms[k].polygon = std::move(outlines[k]);
  m.wall_layout.update(g);
  map_.wall_segments = m.wall_layout.segments();
  *layout_ms = msSince(t0);

  const auto t1 = std::chrono::steady_clock::now();
  computeFrontiers(o, near, base, map);
  *frontiers_ms = msSince(t1);

  // Completeness: no frontier in the room, a stable area and fully seen —
  // few of its cells border unknown space larger than furniture (a long
  // shadow across a room, the unseen rest of the building).
  std::set<int> with_frontier;
  for (const Frontier& f : map_.frontiers)
    for (const Vec2& c : f.cells) with_frontier.insert(map_.roomAt(c));
  std::vector<int> unknown_edge;  // counted only once some room may freeze
  for (MapRoom& r : map_.rooms) {
    const auto prev = m.previous_cells.find(r.id);
    if (!m.frozen.count(r.id) && prev != m.previous_cells.end() && !with_frontier.count(r.id) &&
        std::abs(r.cells - prev->second) <= o.mapper.complete_area_change * r.cells &&
        r.cells * g.resolution * g.resolution >= o.mapper.complete_min_area) {
      if (unknown_edge.empty()) unknown_edge = unknownEdgeCells(g, out, bx0, by0, bx1, by1, cells_of.size(), o.rooms);
      const int edge = static_cast<size_t>(r.id) < unknown_edge.size() ? unknown_edge[r.id] : 0;
      if (edge <= o.mapper.complete_unknown_edge * r.cells) m.frozen.insert(r.id);
    }
    r.complete = m.frozen.count(r.id) > 0;
  }
  m.previous_cells.clear();
  for (const MapRoom& r : map_.rooms) m.previous_cells[r.id] = r.cells;
}

}  // namespace

void HybridMapper::refreshMap() {
  map_.band = impl_->layers.band();
  map_.walls = impl_->layers.walls();
  map_.proposals = impl_->tracker.tracks();
  // The layout's labels follow the grid when it grew: the memory's, or
  // while a layout runs on the worker (it holds the memory) the published.
  Impl& m = *impl_;
  if (m.pending.valid()) {
    moveLabels(map_.walls, &map_.room_label, &m.pub_origin, &m.pub_width, &m.pub_height);
    return;
  }
  LayoutMemory& mem = m.mem;
  moveLabels(map_.walls, &mem.labels, &mem.label_origin, &mem.label_width, &mem.label_height);
  map_.room_label = mem.labels;
  m.pub_origin = mem.label_origin;
  m.pub_width = mem.label_width;
  m.pub_height = mem.label_height;
}

void HybridMapper::updateLayout() {
  finishLayout();
  Impl& m = *impl_;
  times_.layout_ran = times_.layout_applied = true;
  m.since_layout = 0;
  refreshMap();  // grids current, old labels moved onto them
  runLayout(options_, m.layers.nearSeen(), m.last_base, &m.mem, &map_, &times_.layout_ms, &times_.frontiers_ms);
  ++map_.layout_updates;
}

void HybridMapper::launchLayout() {
  Impl& m = *impl_;
  times_.layout_ran = true;
  m.since_layout = 0;
  refreshMap();
  LayoutJob job(std::move(m.mem));
  job.map.band = map_.band;
  job.map.walls = map_.walls;
  job.map.obstacle_layer = map_.obstacle_layer;
  job.near = m.layers.nearSeen();
  job.base = m.last_base;
  m.pending = std::async(std::launch::async, [o = options_, job = std::move(job)]() mutable {
    runLayout(o, job.near, job.base, &job.mem, &job.map, &job.layout_ms, &job.frontiers_ms);
    return std::move(job);
  });
  m.apply_at = map_.scans + options_.mapper.layout_lag;
}

void HybridMapper::applyLayout() {
  Impl& m = *impl_;
  const auto t = std::chrono::steady_clock::now();
  LayoutJob job = m.pending.get();
  times_.layout_wait_ms = msSince(t);
  m.mem = std::move(job.mem);
  map_.rooms = std::move(job.map.rooms);
  map_.wall_segments = std::move(job.map.wall_segments);
  map_.frontiers = std::move(job.map.frontiers);
  ++map_.layout_updates;
  times_.layout_applied = true;
  times_.layout_ms = job.layout_ms;
  times_.frontiers_ms = job.frontiers_ms;
  refreshMap();  // its labels published, both moved onto the grid as it is now
}

void HybridMapper::finishLayout() {
  if (impl_->pending.valid()) applyLayout();
}

bool HybridMapper::judgeProposal(int id, ProposalState state) {
  const bool ok = impl_->tracker.setState(id, state);
  map_.proposals = impl_->tracker.tracks();
  // A rejected proposal is an obstacle.
  if (ok && state == ProposalState::kRejected)
    for (const TrackedProposal& t : map_.proposals)
      if (t.id == id) {
        impl_->obstacle_layer.insert({t.last.footprint}, map_.stamp);
        map_.obstacle_layer = impl_->obstacle_layer.obstacles();
      }
  return ok;
}

bool HybridMapper::removeProposal(int id) {
  const bool ok = impl_->tracker.remove(id);
  map_.proposals = impl_->tracker.tracks();
  return ok;
}

void HybridMapper::clearArea(const Polygon2& area) {
  impl_->layers.clearArea(area);
  impl_->obstacle_layer.subtract(area);
  map_.obstacle_layer = impl_->obstacle_layer.obstacles();
  ++map_.version;
  map_.band = impl_->layers.band();
  map_.walls = impl_->layers.walls();
}

// ------------------------------------------------------------------ save / load

namespace {

std::string hex(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

template <typename T>
void writeBlob(std::ofstream& os, const std::vector<T>& v) {
  const uint64_t n = v.size();
  os.write(reinterpret_cast<const char*>(&n), sizeof n);
  os.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

template <typename T>
bool readBlob(std::ifstream& is, std::vector<T>* v, uint64_t expected) {
  uint64_t n = 0;
  if (!is.read(reinterpret_cast<char*>(&n), sizeof n) || n != expected) return false;
  v->resize(n);
  return static_cast<bool>(is.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(T))));
}

void writePolygon(std::ostream& os, const Polygon2& p) {
  os << p.size();
  for (const Vec2& v : p) os << ' ' << hex(v.x()) << ' ' << hex(v.y());
}

}  // namespace

void HybridMapper::save(const std::string& dir) {
  finishLayout();  // the memory back from the worker, its layout applied
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const Impl& m = *impl_;
  const OccupancyLayers::State s = m.layers.state();
  {
    std::ofstream os(fs::path(dir) / "layers.bin", std::ios::binary);
    if (!os) throw InputError(dir + "/layers.bin", "cannot write");
    writeBlob(os, s.band);
    writeBlob(os, s.walls);
    writeBlob(os, s.seen);
    writeBlob(os, s.near);
    writeBlob(os, m.mem.labels);
    writeBlob(os, s.top);  // version 2
  }
  std::ofstream os(fs::path(dir) / "hybrid_map.txt");
  if (!os) throw InputError(dir + "/hybrid_map.txt", "cannot write");
  os << "trolleybot-hybrid-map 2\n";
  os << "grid " << hex(s.origin.x()) << ' ' << hex(s.origin.y()) << ' ' << s.width << ' ' << s.height << ' ' << s.scans
     << '\n';
  os << "labels " << hex(m.mem.label_origin.x()) << ' ' << hex(m.mem.label_origin.y()) << ' ' << m.mem.label_width
     << ' ' << m.mem.label_height << '\n';
  os << "counters " << map_.scans << ' ' << map_.layout_updates << ' ' << hex(map_.stamp) << ' ' << m.mem.next_room_id
     << ' ' << m.since_layout << ' ' << warnings_ << ' ' << m.tracker.nextId() << ' ' << hex(m.last_base.x()) << ' '
     << hex(m.last_base.y()) << '\n';
  os << "frozen " << m.mem.frozen.size();
  for (int id : m.mem.frozen) os << ' ' << id;
  os << '\n';
  os << "previous " << m.mem.previous_cells.size();
  for (const auto& [id, cells] : m.mem.previous_cells) os << ' ' << id << ' ' << cells;
  os << '\n';
  for (const MapRoom& r : map_.rooms) {
    os << "room " << r.id << ' ' << r.corridor << ' ' << r.neighbours << ' ' << r.cells << ' ' << hex(r.centroid.x())
       << ' ' << hex(r.centroid.y()) << ' ' << r.complete << ' ';
    writePolygon(os, r.polygon);
    os << '\n';
  }
  for (const WallSegment& w : m.mem.wall_layout.segments())
    os << "wall " << w.id << ' ' << hex(w.a.x()) << ' ' << hex(w.a.y()) << ' ' << hex(w.b.x()) << ' ' << hex(w.b.y())
       << '\n';
  for (const TrackedProposal& t : m.tracker.tracks()) {
    const ShapeFeatures& f = t.last;
    os << "proposal " << t.id << ' ' << static_cast<int>(t.state) << ' ' << hex(t.centroid.x()) << ' '
       << hex(t.centroid.y()) << ' ' << t.sightings << ' ' << hex(t.first_seen) << ' ' << hex(t.last_seen) << ' '
       << f.points << ' ' << hex(f.area) << ' ' << hex(f.volume) << ' ' << hex(f.i1) << ' ' << hex(f.i2) << ' '
       << hex(f.centroid.x()) << ' ' << hex(f.centroid.y()) << ' ' << hex(f.centroid.z()) << ' ';
    writePolygon(os, f.footprint);
    os << '\n';
  }
  for (const Frontier& f : map_.frontiers) {
    os << "frontier " << f.room << ' ' << hex(f.target.x()) << ' ' << hex(f.target.y()) << ' ';
    writePolygon(os, f.cells);  // the cells as a point list
    os << '\n';
  }
  for (const Polygon2& p : map_.obstacles) {
    os << "obstacle ";
    writePolygon(os, p);
    os << '\n';
  }
  os << "obstacle_layer " << m.obstacle_layer.nextId() << ' ' << m.since_prune << '\n';
  for (const MapObstacle& o : m.obstacle_layer.obstacles()) {
    os << "map_obstacle " << o.id << ' ' << o.sightings << ' ' << hex(o.first_seen) << ' ' << hex(o.last_seen) << ' ';
    writePolygon(os, o.polygon);
    os << '\n';
  }
  os << "end\n";
  if (!os) throw InputError(dir + "/hybrid_map.txt", "write failed");
}

HybridMapper HybridMapper::load(const std::string& dir, const WorldModelOptions& options, const RobotModel& robot) {
  namespace fs = std::filesystem;
  HybridMapper mapper(options, robot);
  Impl& m = *mapper.impl_;
  const std::string txt = (fs::path(dir) / "hybrid_map.txt").string();
  std::ifstream is(txt);
  if (!is) throw InputError(txt, "cannot open");
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) -> void { throw InputError(txt + ":" + std::to_string(line_no), what); };
  auto next = [&]() -> std::istringstream {
    if (!std::getline(is, line)) fail("unexpected end of file");
    ++line_no;
    return std::istringstream(line);
  };
  auto real = [&](std::istringstream& ls) {
    std::string tok;
    ls >> tok;
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0') fail("expected a number, got '" + tok + "'");
    return v;
  };
  auto integer = [&](std::istringstream& ls) {
    long long v = 0;
    if (!(ls >> v)) fail("expected an integer");
    return v;
  };
  auto polygon = [&](std::istringstream& ls) {
    const long long k = integer(ls);
    if (k < 0 || k > 100000) fail("bad vertex count");
    Polygon2 p;
    for (long long i = 0; i < k; ++i) {
      const double x = real(ls), y = real(ls);
      p.emplace_back(x, y);
    }
    return p;
  };
  bool has_heights = false;  // version 2 saves each cell's highest band return
  auto expect = [&](std::istringstream& ls, const char* word) {
    std::string w;
    ls >> w;
    if (w != word) fail(std::string("expected '") + word + "', got '" + w + "'");
  };
  {
    auto ls = next();
    std::string magic;
    int version = 0;
    ls >> magic >> version;
    if (magic != "trolleybot-hybrid-map" || (version != 1 && version != 2))
      fail("not a trolleybot hybrid map (version 1 or 2)");
    has_heights = version >= 2;
  }
  OccupancyLayers::State s;
  {
    auto ls = next();
    expect(ls, "grid");
    s.origin = {real(ls), real(ls)};
    s.width = static_cast<int>(integer(ls));
    s.height = static_cast<int>(integer(ls));
    s.scans = static_cast<int>(integer(ls));
    if (s.width < 0 || s.height < 0 || static_cast<int64_t>(s.width) * s.height > 400000000) fail("bad grid size");
  }
  {
    auto ls = next();
    expect(ls, "labels");
    m.mem.label_origin = {real(ls), real(ls)};
    m.mem.label_width = static_cast<int>(integer(ls));
    m.mem.label_height = static_cast<int>(integer(ls));
    if (m.mem.label_width < 0 || m.mem.label_height < 0 ||
        static_cast<int64_t>(m.mem.label_width) * m.mem.label_height > 400000000)
      fail("bad label grid size");
  }
  int next_proposal = 0;
  {
    auto ls = next();
    expect(ls, "counters");
    mapper.map_.scans = static_cast<int>(integer(ls));
    mapper.map_.layout_updates = static_cast<int>(integer(ls));
    mapper.map_.stamp = real(ls);
    m.mem.next_room_id = static_cast<int>(integer(ls));
    m.since_layout = static_cast<int>(integer(ls));
    mapper.warnings_ = static_cast<int>(integer(ls));
    next_proposal = static_cast<int>(integer(ls));
    m.last_base = {real(ls), real(ls)};
  }
  {
    auto ls = next();
    expect(ls, "frozen");
    const long long k = integer(ls);
    for (long long i = 0; i < k; ++i) m.mem.frozen.insert(static_cast<int>(integer(ls)));
  }
  {
    auto ls = next();
    expect(ls, "previous");
    const long long k = integer(ls);
    for (long long i = 0; i < k; ++i) {
      const int id = static_cast<int>(integer(ls));
      m.mem.previous_cells[id] = static_cast<int>(integer(ls));
    }
  }
  std::vector<TrackedProposal> tracks;
  std::vector<Frontier> frontiers;
  std::vector<MapObstacle> layer;
  std::vector<WallSegment> walls;
  int next_obstacle = 1;
  for (;;) {
    auto ls = next();
    std::string kind;
    ls >> kind;
    if (kind == "end") break;
    if (kind == "room") {
      MapRoom r;
      r.id = static_cast<int>(integer(ls));
      r.corridor = integer(ls) != 0;
      r.neighbours = static_cast<int>(integer(ls));
      r.cells = static_cast<int>(integer(ls));
      r.centroid = {real(ls), real(ls)};
      r.complete = integer(ls) != 0;
      ls >> std::ws;
      if (!ls.eof()) r.polygon = polygon(ls);  // saves before the layout's geometry have none
      mapper.map_.rooms.push_back(r);
    } else if (kind == "wall") {
      WallSegment w;
      w.id = static_cast<int>(integer(ls));
      w.a = {real(ls), real(ls)};
      w.b = {real(ls), real(ls)};
      if (w.id <= 0) fail("bad wall segment id");
      walls.push_back(w);
    } else if (kind == "proposal") {
      TrackedProposal t;
      t.id = static_cast<int>(integer(ls));
      const long long st = integer(ls);
      if (st < 0 || st > 3) fail("bad proposal state");
      t.state = static_cast<ProposalState>(st);
      t.centroid = {real(ls), real(ls)};
      t.sightings = static_cast<int>(integer(ls));
      t.first_seen = real(ls);
      t.last_seen = real(ls);
      ShapeFeatures& f = t.last;
      f.points = static_cast<int>(integer(ls));
      f.area = real(ls);
      f.volume = real(ls);
      f.i1 = real(ls);
      f.i2 = real(ls);
      f.centroid = {real(ls), real(ls), real(ls)};
      f.footprint = polygon(ls);
      tracks.push_back(std::move(t));
    } else if (kind == "frontier") {
      Frontier f;
      f.room = static_cast<int>(integer(ls));
      f.target = {real(ls), real(ls)};
      f.cells = polygon(ls);
      frontiers.push_back(std::move(f));
    } else if (kind == "obstacle") {
      mapper.map_.obstacles.push_back(polygon(ls));
    } else if (kind == "obstacle_layer") {
      next_obstacle = static_cast<int>(integer(ls));
      m.since_prune = static_cast<int>(integer(ls));
    } else if (kind == "map_obstacle") {
      MapObstacle o;
      o.id = static_cast<int>(integer(ls));
      o.sightings = static_cast<int>(integer(ls));
      o.first_seen = real(ls);
      o.last_seen = real(ls);
      o.polygon = polygon(ls);
      layer.push_back(std::move(o));
    } else {
      fail("unknown record '" + kind + "'");
    }
  }
  m.tracker.restore(std::move(tracks), next_proposal);
  m.mem.wall_layout.restore(walls);
  mapper.map_.wall_segments = std::move(walls);
  if (!m.obstacle_layer.restore(std::move(layer), next_obstacle))
    fail("an obstacle of the layer is degenerate or its id is not below the next id");
  const std::string bin = (fs::path(dir) / "layers.bin").string();
  std::ifstream bs(bin, std::ios::binary);
  if (!bs) throw InputError(bin, "cannot open");
  const uint64_t cells = static_cast<uint64_t>(s.width) * s.height;
  if (!readBlob(bs, &s.band, cells) || !readBlob(bs, &s.walls, cells) || !readBlob(bs, &s.seen, cells) ||
      !readBlob(bs, &s.near, cells) ||
      !readBlob(bs, &m.mem.labels, static_cast<uint64_t>(m.mem.label_width) * m.mem.label_height) ||
      (has_heights && !readBlob(bs, &s.top, cells)))
    throw InputError(bin, "truncated or does not match hybrid_map.txt's grid");
  if (!m.layers.restore(std::move(s))) throw InputError(bin, "layer sizes do not match");
  std::vector<MapRoom> rooms = mapper.map_.rooms;
  mapper.refreshMap();
  mapper.map_.rooms = rooms;
  mapper.map_.frontiers = std::move(frontiers);  // as of the last layout update, like the saved mapper's
  mapper.map_.obstacle_layer = m.obstacle_layer.obstacles();
  return mapper;
}

}  // namespace trolleybot::world_model
