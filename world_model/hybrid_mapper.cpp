#include "world_model/hybrid_mapper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "world_model/hybrid_mapper_internal.h"

#include "common/errors.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/obstacle_layer.h"
#include "world_model/occupancy_layers.h"
#include "world_model/occupancy_map.h"
#include "world_model/room_segmentation.h"

namespace trolleybot::world_model {

using namespace mapper_internal;

namespace mapper_internal {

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

}  // namespace mapper_internal

namespace {

/// Calls `f(cell)` for each cell of `band` whose centre lies in `poly` or
/// within `grow` of it.
template <typename F>
void forCellsOf(const OccupancyGrid2D& band, const Polygon2& poly, double grow, F&& f) {
  Vec2 lo = poly.front(), hi = poly.front();
  for (const Vec2& v : poly) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double res = band.resolution;
  const int x0 = static_cast<int>(std::floor((lo.x() - grow - band.origin.x()) / res));
  const int y0 = static_cast<int>(std::floor((lo.y() - grow - band.origin.y()) / res));
  const int x1 = static_cast<int>(std::floor((hi.x() + grow - band.origin.x()) / res));
  const int y1 = static_cast<int>(std::floor((hi.y() + grow - band.origin.y()) / res));
  for (int y = std::max(0, y0); y <= std::min(band.height - 1, y1); ++y)
    for (int x = std::max(0, x0); x <= std::min(band.width - 1, x1); ++x) {
      const Vec2 c = band.center(x, y);
      const bool inside = pointInPolygon(poly, c) || (grow > 0.0 && distanceToPolygonBoundary(poly, c) <= grow);
      if (inside) f(band.cells[static_cast<size_t>(y) * band.width + x]);
    }
}

/// The share of `poly`'s cells (centres inside) the band holds free; 0 for none.
double freeShare(const OccupancyGrid2D& band, const Polygon2& poly) {
  int inside = 0, free = 0;
  forCellsOf(band, poly, 0.0, [&](Cell c) {
    ++inside;
    free += c == Cell::kFree;
  });
  return inside ? static_cast<double>(free) / inside : 0.0;
}

/// How many cells the band holds occupied in `poly` or within half a cell of it.
int occupiedCells(const OccupancyGrid2D& band, const Polygon2& poly) {
  int n = 0;
  forCellsOf(band, poly, 0.5 * band.resolution, [&](Cell c) { n += c == Cell::kOccupied; });
  return n;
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
  // Convex hulls, not traced outlines of the clusters' cells: the outlines
  // scored lower on both precision and recall (trolleybot eval objects).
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
  bool apply = m.pending.valid() && (map_.scans >= m.apply_at || due);
  // On the wall clock (a robot) a layout is applied when it has arrived,
  // never waited for; the next one starts after that.
  if (apply && m.workers && m.workers->timing() == WorkTiming::kWallClock && !m.pending.due()) apply = false;
  if (apply) applyLayout();
  const bool busy = m.pending.valid();
  if (due && !busy && options_.mapper.layout_thread && map_.layout_updates > 0)
    launchLayout();
  else if (due && !busy)
    updateLayout();
  else if (!apply)
    refreshMap();
  t = std::chrono::steady_clock::now();
  updateObstacleLayer(scan, base, tracked, ids, outlines);  // reads the walls layer just refreshed
  times_.obstacles_ms = msSince(t);
  times_.total_ms = p.times.mask_ms + p.times.segmentation_ms + p.times.objects_ms + msSince(t0);
  return map_;
}

std::vector<Polygon2> HybridMapper::confirmedFootprints(std::vector<Polygon2> footprints, double stamp) {
  const double confirm = options_.obstacles.confirm_time;
  if (!(confirm > 0.0)) return footprints;
  auto& recent = impl_->recent_footprints;
  while (!recent.empty() && recent.front().first < stamp - 2.0 * confirm) recent.pop_front();
  using Box = Impl::FootprintBox;
  auto boxOf = [](const Polygon2& p) {
    Box b{p.front(), p.front()};
    for (const Vec2& v : p) {
      b.lo = b.lo.cwiseMin(v);
      b.hi = b.hi.cwiseMax(v);
    }
    return b;
  };
  auto area = [](const Box& b) { return std::max(0.0, b.hi.x() - b.lo.x()) * std::max(0.0, b.hi.y() - b.lo.y()); };
  std::vector<Polygon2> kept;
  std::vector<Box> boxes;
  for (const Polygon2& f : footprints) {
    if (f.empty()) continue;
    const Box a = boxOf(f);
    boxes.push_back(a);
    bool stays = false;
    for (const auto& [t, earlier] : recent) {
      if (t > stamp - confirm) break;  // too recent to tell standing from walking
      for (const Box& b : earlier) {
        const Box both{a.lo.cwiseMax(b.lo), a.hi.cwiseMin(b.hi)};
        // Thin footprints (a wall's edge) have little area: at least a
        // 5 cm square counts.
        const double smaller = std::max(std::min(area(a), area(b)), 0.0025);
        if (both.hi.x() >= both.lo.x() && both.hi.y() >= both.lo.y() && area(both) >= smaller / 3.0) stays = true;
      }
      if (stays) break;
    }
    if (stays) kept.push_back(f);
  }
  recent.emplace_back(stamp, std::move(boxes));
  return kept;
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
  m.obstacle_layer.insert(confirmedFootprints(std::move(footprints), scan.stamp), scan.stamp);
  // Pockets of an obstacle's hull that the band layer never saw free join it.
  const OccupancyGrid2D& band = map_.band;
  m.obstacle_layer.fillPockets([&](const Polygon2& pocket) { return freeShare(band, pocket); });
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
    m.last_free =
        scanFreeSpace(scan.sensor_pose.position(), xy, z, options_.occupancy.band_low, options_.occupancy.band_high,
                      options_.obstacles.prune_range, options_.obstacles.prune_bins);
    m.obstacle_layer.prune(m.last_free);
    // What moved away out of every scan's sight: the band layer forgot its
    // cells (occupancy.forget_moved_after); the obstacle goes with them.
    const double forget = options_.occupancy.forget_moved_after;
    if (forget > 0.0)
      m.obstacle_layer.forget(scan.stamp - forget,
                              [&](const MapObstacle& o) { return occupiedCells(band, o.polygon) == 0; });
  }
  map_.obstacle_layer = m.obstacle_layer.obstacles();
}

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
  Workers* w = m.workers;
  if (!w) {
    if (!m.own_workers) m.own_workers = std::make_unique<Workers>(1, WorkTiming::kSimulated);
    w = m.own_workers.get();
  }
  auto shared = std::make_shared<LayoutJob>(std::move(job));
  // One unit of work: its use is fixed by layout_lag (in scans), not by W.
  m.pending = w->submit<LayoutJob>(1.0, [o = options_, shared](WorkMeter& meter) {
    LayoutJob& j = *shared;
    runLayout(o, j.near, j.base, &j.mem, &j.map, &j.layout_ms, &j.frontiers_ms);
    meter.add(1);
    return std::move(j);
  });
  m.apply_at = map_.scans + options_.mapper.layout_lag;
}

void HybridMapper::applyLayout() {
  Impl& m = *impl_;
  const auto t = std::chrono::steady_clock::now();
  LayoutJob job = m.pending.waitAndTake();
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

void HybridMapper::setWorkers(Workers* workers) {
  finishLayout();
  impl_->workers = workers;
}

bool HybridMapper::layoutPending() const { return impl_->pending.valid(); }
long HybridMapper::forgottenCells() const { return impl_->layers.forgotten(); }
HybridMapper::Appearance HybridMapper::appearedIn(const Polygon2& area, double after) const {
  const OccupancyLayers::Appearance a = impl_->layers.appearedInside(area, after);
  return {a.occupied, a.appeared};
}

std::vector<uint8_t> HybridMapper::notSeenNearSince(double since, const OccupancyGrid2D& like) const {
  return impl_->layers.notSeenNearSince(since, like);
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

int HybridMapper::clearSeenFree(const Vec2& centre, double radius) {
  const ScanFreeSpace& fs = impl_->last_free;
  const int bins = static_cast<int>(fs.free_range.size());
  if (bins == 0) return 0;
  const double margin = options_.occupancy.resolution;     // a cell short of the return: not the return's own cell
  const double near = options_.obstacles.prune_min_range;  // nearer, low things may lie under every beam
  const int cleared = impl_->layers.clearOccupied(centre, radius, [&](const Vec2& c) {
    const Vec2 d = c - fs.sensor;
    if (d.norm() < near) return false;
    const int bin =
        std::clamp(static_cast<int>(std::floor((std::atan2(d.y(), d.x()) + M_PI) / (2 * M_PI) * bins)), 0, bins - 1);
    return d.norm() + margin < fs.free_range[static_cast<size_t>(bin)];
  });
  impl_->obstacle_layer.prune(fs);
  map_.obstacle_layer = impl_->obstacle_layer.obstacles();
  ++map_.version;
  map_.band = impl_->layers.band();
  map_.walls = impl_->layers.walls();
  return cleared;
}

void HybridMapper::clearArea(const Polygon2& area) {
  impl_->layers.clearArea(area);
  impl_->obstacle_layer.subtract(area);
  map_.obstacle_layer = impl_->obstacle_layer.obstacles();
  ++map_.version;
  map_.band = impl_->layers.band();
  map_.walls = impl_->layers.walls();
}

}  // namespace trolleybot::world_model
