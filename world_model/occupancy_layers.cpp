#include "world_model/occupancy_layers.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/errors.h"

namespace trolleybot::world_model {

namespace {
// OctoMap's defaults: P(hit) 0.7, P(miss) 0.4, clamping 0.1192 / 0.971.
constexpr float kHit = 0.847298f, kMiss = -0.405465f, kMin = -1.99243f, kMax = 3.50656f;
// A band hit on a cell below this marks it moved: two misses' worth free.
constexpr float kHeldFree = 2.0f * kMiss;
constexpr float kNotMoved = -std::numeric_limits<float>::infinity();
constexpr float kNever = std::numeric_limits<float>::infinity();  ///< free_since_ of a cell never seen free from near
constexpr float kNotSeen = -std::numeric_limits<float>::infinity();  ///< near_last_ of a cell never seen from near
constexpr uint8_t kFreeMark = 1, kBandHit = 2, kWallHit = 4, kNear = 8;
}  // namespace

OccupancyLayers::OccupancyLayers(const OccupancyOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("occupancy options", why);
}

void OccupancyLayers::ensure(const Vec2& lo, const Vec2& hi) {
  const double res = options_.resolution;
  if (width_ > 0 && lo.x() >= origin_.x() && lo.y() >= origin_.y() && hi.x() < origin_.x() + width_ * res &&
      hi.y() < origin_.y() + height_ * res)
    return;
  // Grow with a margin (10 m) on the lattice of multiples of res, so that
  // growth is rare and cells keep their places.
  const double margin = 10.0;
  Vec2 new_lo = lo - Vec2(margin, margin), new_hi = hi + Vec2(margin, margin);
  if (width_ > 0) {
    new_lo = new_lo.cwiseMin(origin_);
    new_hi = new_hi.cwiseMax(origin_ + res * Vec2(width_, height_));
  }
  const Vec2 o(std::floor(new_lo.x() / res) * res, std::floor(new_lo.y() / res) * res);
  const int w = static_cast<int>(std::ceil((new_hi.x() - o.x()) / res));
  const int h = static_cast<int>(std::ceil((new_hi.y() - o.y()) / res));
  std::vector<float> band(static_cast<size_t>(w) * h, 0.0f), walls(band.size(), 0.0f);
  std::vector<uint8_t> seen(band.size(), 0), mark(band.size(), 0), near(band.size(), 0);
  std::vector<float> top(band.size(), -std::numeric_limits<float>::infinity());
  std::vector<int32_t> stamp(band.size(), -1), end_stamp(band.size(), -1), end_index(band.size(), 0);
  std::vector<float> moved(band.size(), kNotMoved), free_since(band.size(), kNever), first_hit(band.size(), kNever);
  std::vector<float> near_last(band.size(), kNotSeen);
  const int dx = static_cast<int>(std::lround((origin_.x() - o.x()) / res));
  const int dy = static_cast<int>(std::lround((origin_.y() - o.y()) / res));
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const size_t from = static_cast<size_t>(y) * width_ + x, to = static_cast<size_t>(y + dy) * w + (x + dx);
      band[to] = band_[from];
      walls[to] = walls_[from];
      seen[to] = seen_[from];
      near[to] = near_[from];
      top[to] = top_[from];
      moved[to] = moved_[from];
      free_since[to] = free_since_[from];
      first_hit[to] = first_hit_[from];
      near_last[to] = near_last_[from];
    }
  for (int32_t& i : moved_cells_) i = static_cast<int32_t>((i / width_ + dy) * w + (i % width_ + dx));
  origin_ = o;
  width_ = w;
  height_ = h;
  band_.swap(band);
  walls_.swap(walls);
  seen_.swap(seen);
  near_.swap(near);
  top_.swap(top);
  moved_.swap(moved);
  free_since_.swap(free_since);
  first_hit_.swap(first_hit);
  near_last_.swap(near_last);
  stamp_.swap(stamp);
  mark_.swap(mark);
  end_stamp_.swap(end_stamp);
  end_index_.swap(end_index);
}

bool OccupancyLayers::insert(const Scan& scan, const SegmentedScan& seg) {
  if (seg.label.size() != scan.points.size() || scan.points.empty() || !scan.sensor_pose.isFinite() ||
      !std::isfinite(scan.sensor_height))
    return false;
  const double res = options_.resolution, max_range = options_.max_range;
  const Vec2 sensor = scan.sensor_pose.position();
  ensure(sensor - Vec2(max_range, max_range), sensor + Vec2(max_range, max_range));
  const ScanToMap to_map(scan);
  const int32_t id = scans_;
  std::vector<int> touched;  // cells marked in this scan
  auto cellIndex = [&](const Vec2& p) {
    const int x = static_cast<int>(std::floor((p.x() - origin_.x()) / res));
    const int y = static_cast<int>(std::floor((p.y() - origin_.y()) / res));
    return std::pair{x, y};
  };
  auto markCell = [&](int x, int y, uint8_t m) {
    const size_t i = static_cast<size_t>(y) * width_ + x;
    if (stamp_[i] != id) {
      stamp_[i] = id;
      mark_[i] = 0;
      touched.push_back(static_cast<int>(i));
    }
    mark_[i] |= m;
  };
  // Endpoints first (one ray per endpoint cell), with what they hit.
  std::vector<std::pair<int, int>> ends;
  std::vector<Vec2> end_points;
  std::vector<double> end_z;
  std::vector<uint8_t> end_hits;
  for (size_t k = 0; k < seg.label.size(); ++k) {
    const SegmentClass c = seg.label[k];
    if (c != SegmentClass::kWall && c != SegmentClass::kNonArch && c != SegmentClass::kGround) continue;
    const Eigen::Vector3d m = to_map(scan.points[k]);
    if (!m.allFinite() || m.z() > options_.band_high + res) continue;
    Vec2 p(m.x(), m.y());
    double z = m.z();
    uint8_t hit = 0;
    const double d = (p - sensor).norm();
    if (d > max_range) {
      p = sensor + (p - sensor) * (max_range / d);  // cut: free up to max_range, no endpoint
      z = scan.sensor_height + (z - scan.sensor_height) * (max_range / d);
    } else if (c != SegmentClass::kGround && m.z() > options_.band_low && m.z() < options_.band_high) {
      hit = kBandHit | (c == SegmentClass::kWall ? kWallHit : 0);
    }
    const auto [x, y] = cellIndex(p);
    if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;  // cannot happen (ensure), but never out of bounds
    const size_t i = static_cast<size_t>(y) * width_ + x;
    if (end_stamp_[i] != id) {
      end_stamp_[i] = id;
      end_index_[i] = static_cast<int32_t>(ends.size());
      ends.push_back({x, y});
      end_points.push_back(p);
      end_z.push_back(z);
      end_hits.push_back(hit);
    } else {
      // One ray per endpoint cell: the lowest beam's, the one nearest the
      // floor all the way (rows come highest first).
      end_hits[end_index_[i]] |= hit;
      end_z[end_index_[i]] = std::min(end_z[end_index_[i]], z);
    }
    if (hit) top_[i] = std::max(top_[i], static_cast<float>(m.z()));
  }
  // Rays: every cell from the sensor's to the endpoint's, exclusive.
  const auto [sx, sy] = cellIndex(sensor);
  for (size_t e = 0; e < ends.size(); ++e) {
    const Vec2 dir = end_points[e] - sensor;
    int x = sx, y = sy;
    const int ex = ends[e].first, ey = ends[e].second;
    const int step_x = dir.x() > 0 ? 1 : -1, step_y = dir.y() > 0 ? 1 : -1;
    const double inv_x = std::abs(dir.x()) > 1e-12 ? 1.0 / std::abs(dir.x()) : 1e30;
    const double inv_y = std::abs(dir.y()) > 1e-12 ? 1.0 / std::abs(dir.y()) : 1e30;
    const double bx = origin_.x() + (x + (step_x > 0 ? 1 : 0)) * res,
                 by = origin_.y() + (y + (step_y > 0 ? 1 : 0)) * res;
    double t_x = std::abs(bx - sensor.x()) * inv_x, t_y = std::abs(by - sensor.y()) * inv_y;
    const double dt_x = res * inv_x, dt_y = res * inv_y;
    // t runs over [0, 1] along the beam: past 1 (rounding at a cell
    // corner) the endpoint's cell is reached whatever x, y say.
    const double len = dir.norm();
    const double near_t = len > 1e-9 ? options_.near_range / len : 1e30;  // the part of the beam seen near
    // The beam's height along it: in a cell, lowest where it leaves it
    // (descending) or enters it (rising).
    const double z0 = scan.sensor_height, dz = end_z[e] - z0, pass = options_.pass_over_margin;
    double t_prev = 0.0;
    while ((x != ex || y != ey) && std::min(t_x, t_y) <= 1.0 && x >= 0 && y >= 0 && x < width_ && y < height_) {
      const double t_next = std::min(t_x, t_y);
      const double low = z0 + dz * (dz < 0.0 ? std::min(t_next, 1.0) : t_prev);
      // A cell never hit is cleared by a beam no higher than the sensor (one
      // rising above it passes over whatever is lower than its own height
      // there and saw none of it), one hit by a beam below its highest return.
      const float top = top_[static_cast<size_t>(y) * width_ + x];
      const bool over = low > (std::isfinite(top) ? top : z0) + pass;
      markCell(x, y, (t_prev <= near_t ? kNear : 0) | (over ? 0 : kFreeMark));
      t_prev = t_next;
      if (t_x < t_y) {
        x += step_x;
        t_x += dt_x;
      } else {
        y += step_y;
        t_y += dt_y;
      }
    }
    markCell(ex, ey, (end_hits[e] ? end_hits[e] : kFreeMark) | (len <= options_.near_range ? kNear : 0));
  }
  // A hit on a free cell is a moved one only where its eight neighbours are
  // known and free or moved themselves. A wall's face fails: the cells
  // behind it are unknown or hit, never seen free. (Beams grazing a wall
  // cross its face's cells in 2D: those seen far along a wall are free
  // before a nearer view hits them. Forgotten out of view, they would open
  // the wall to the planners.)
  auto openAround = [&](int i) {
    const int x = i % width_, y = i / width_;
    if (x <= 0 || y <= 0 || x >= width_ - 1 || y >= height_ - 1) return false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const size_t n = static_cast<size_t>(y + dy) * width_ + (x + dx);
        if (n == static_cast<size_t>(i)) continue;
        if (!seen_[n] || (band_[n] > 0.0f && !std::isfinite(moved_[n]))) return false;
      }
    return true;
  };
  // Apply: a hit in a cell this scan wins over its misses (OctoMap's
  // discretized insertion does the same per voxel).
  // Stamps are kept as floats from the first scan's time: a ROS stamp (s
  // since 1970, 1.7e9) as a float has steps of 128 s.
  if (scans_ == 0) epoch_ = scan.stamp;
  const float t = static_cast<float>(scan.stamp - epoch_);
  for (int i : touched) {
    const uint8_t m = mark_[i];
    if (!(m & (kBandHit | kWallHit | kFreeMark))) continue;  // only passed over: not seen
    if (m & kBandHit) {
      if (std::isfinite(moved_[i])) {
        moved_[i] = t;
      } else if (seen_[i] && band_[i] < kHeldFree && openAround(i)) {
        moved_[i] = t;
        moved_cells_.push_back(i);
      }
    }
    seen_[i] = 1;
    if (m & kNear) {
      near_[i] = 1;
      near_last_[i] = t;
    }
    if ((m & kNear) && !(m & kBandHit) && free_since_[i] == kNever) free_since_[i] = t;
    if ((m & kBandHit) && first_hit_[i] == kNever) first_hit_[i] = t;
    band_[i] = std::clamp(band_[i] + ((m & kBandHit) ? kHit : kMiss), kMin, kMax);
    if (!(m & kBandHit) && band_[i] < kHeldFree) moved_[i] = kNotMoved;  // seen free again
    walls_[i] = std::clamp(walls_[i] + ((m & kWallHit) ? kHit : kMiss), kMin, kMax);
  }
  forgetMoved(scan.stamp);
  last_stamp_ = scan.stamp;
  ++scans_;
  return true;
}

void OccupancyLayers::forgetMoved(double now) {
  const double after = options_.forget_moved_after;
  size_t kept = 0;
  for (const int32_t i : moved_cells_) {
    if (!std::isfinite(moved_[i])) continue;  // seen free again, or cleared
    if (after > 0.0 && now - epoch_ - moved_[i] >= after) {
      band_[i] = std::min(band_[i], kMiss);
      moved_[i] = kNotMoved;
      first_hit_[i] = kNever;  // what stood there is gone: the next hit is something new
      ++forgotten_;
      continue;
    }
    moved_cells_[kept++] = i;
  }
  moved_cells_.resize(kept);
}

void OccupancyLayers::forCellsInside(const Polygon2& area, const std::function<void(size_t)>& fn) const {
  if (area.size() < 3 || width_ <= 0) return;
  Vec2 lo = area[0], hi = area[0];
  for (const Vec2& p : area) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double res = options_.resolution;
  const int x0 = std::max(0, static_cast<int>(std::floor((lo.x() - origin_.x()) / res)));
  const int y0 = std::max(0, static_cast<int>(std::floor((lo.y() - origin_.y()) / res)));
  const int x1 = std::min(width_ - 1, static_cast<int>(std::floor((hi.x() - origin_.x()) / res)));
  const int y1 = std::min(height_ - 1, static_cast<int>(std::floor((hi.y() - origin_.y()) / res)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (pointInPolygon(area, origin_ + Vec2((x + 0.5) * res, (y + 0.5) * res)))
        fn(static_cast<size_t>(y) * width_ + x);
}

void OccupancyLayers::clearArea(const Polygon2& area) {
  forCellsInside(area, [&](size_t i) {
    seen_[i] = near_[i] = 1;
    band_[i] = walls_[i] = kMin;
    top_[i] = -std::numeric_limits<float>::infinity();
    moved_[i] = kNotMoved;
    first_hit_[i] = kNever;
    if (free_since_[i] == kNever) free_since_[i] = static_cast<float>(last_stamp_ - epoch_);
    near_last_[i] = static_cast<float>(last_stamp_ - epoch_);
  });
  forgetMoved(-std::numeric_limits<double>::infinity());  // only drops the cells cleared
}

OccupancyLayers::Appearance OccupancyLayers::appearedInside(const Polygon2& area, double after) const {
  Appearance a;
  forCellsInside(area, [&](size_t i) {
    if (band_[i] <= 0.0f || first_hit_[i] == kNever) return;
    ++a.occupied;
    a.appeared += free_since_[i] != kNever && first_hit_[i] - free_since_[i] >= after;
  });
  return a;
}

std::vector<uint8_t> OccupancyLayers::notSeenNearSince(double since, const OccupancyGrid2D& like) const {
  std::vector<uint8_t> stale(static_cast<size_t>(std::max(0, like.width)) * std::max(0, like.height), 1);
  if (width_ <= 0 || stale.empty()) return stale;
  const float t = static_cast<float>(since - epoch_);
  const double res = options_.resolution;
  if (like.width == width_ && like.height == height_ && like.resolution == res && like.origin == origin_) {
    for (size_t i = 0; i < stale.size(); ++i) stale[i] = near_last_[i] < t;  // the layers' own geometry
    return stale;
  }
  for (int y = 0; y < like.height; ++y)
    for (int x = 0; x < like.width; ++x) {
      const Vec2 c = like.center(x, y);
      const int ix = static_cast<int>(std::floor((c.x() - origin_.x()) / res));
      const int iy = static_cast<int>(std::floor((c.y() - origin_.y()) / res));
      if (ix < 0 || iy < 0 || ix >= width_ || iy >= height_) continue;
      stale[static_cast<size_t>(y) * like.width + x] = near_last_[static_cast<size_t>(iy) * width_ + ix] < t;
    }
  return stale;
}

int OccupancyLayers::clearOccupied(const Vec2& centre, double radius, const std::function<bool(const Vec2&)>& free) {
  if (width_ <= 0 || !(radius > 0.0)) return 0;
  const double res = options_.resolution;
  const int x0 = std::max(0, static_cast<int>(std::floor((centre.x() - radius - origin_.x()) / res)));
  const int y0 = std::max(0, static_cast<int>(std::floor((centre.y() - radius - origin_.y()) / res)));
  const int x1 = std::min(width_ - 1, static_cast<int>(std::floor((centre.x() + radius - origin_.x()) / res)));
  const int y1 = std::min(height_ - 1, static_cast<int>(std::floor((centre.y() + radius - origin_.y()) / res)));
  int cleared = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Vec2 c = origin_ + Vec2((x + 0.5) * res, (y + 0.5) * res);
      const size_t i = static_cast<size_t>(y) * width_ + x;
      if ((c - centre).norm() > radius || band_[i] <= 0.0f || !free(c)) continue;
      band_[i] = kMin;
      top_[i] = -std::numeric_limits<float>::infinity();
      moved_[i] = kNotMoved;
      first_hit_[i] = kNever;
      ++cleared;
    }
  forgetMoved(-std::numeric_limits<double>::infinity());
  return cleared;
}

OccupancyLayers::State OccupancyLayers::state() const {
  return {origin_, width_, height_,     scans_,     band_,      walls_,      seen_,  near_,
          top_,    moved_, free_since_, first_hit_, near_last_, last_stamp_, epoch_, forgotten_};
}

bool OccupancyLayers::restore(State s) {
  const size_t n = static_cast<size_t>(std::max(0, s.width)) * std::max(0, s.height);
  if (s.top.empty()) s.top.assign(n, -std::numeric_limits<float>::infinity());  // saved before the heights
  if (s.moved.empty()) s.moved.assign(n, kNotMoved);                            // saved before moved cells
  if (s.free_since.empty()) s.free_since.assign(n, kNever);                     // saved before free_since
  if (s.near_last.empty()) s.near_last.assign(n, kNotSeen);                     // saved before near_last
  if (s.first_hit.empty()) {  // saved before first_hit: what is occupied was hit long ago
    s.first_hit.assign(n, kNever);
    for (size_t i = 0; i < std::min(n, s.band.size()); ++i)
      if (s.band[i] > 0.0f) s.first_hit[i] = -std::numeric_limits<float>::infinity();
  }
  if (s.width < 0 || s.height < 0 || s.band.size() != n || s.walls.size() != n || s.seen.size() != n ||
      s.near.size() != n || s.top.size() != n || s.moved.size() != n || s.free_since.size() != n ||
      s.first_hit.size() != n || s.near_last.size() != n)
    return false;
  origin_ = s.origin;
  width_ = s.width;
  height_ = s.height;
  scans_ = s.scans;
  band_ = std::move(s.band);
  walls_ = std::move(s.walls);
  seen_ = std::move(s.seen);
  near_ = std::move(s.near);
  top_ = std::move(s.top);
  moved_ = std::move(s.moved);
  free_since_ = std::move(s.free_since);
  first_hit_ = std::move(s.first_hit);
  near_last_ = std::move(s.near_last);
  last_stamp_ = s.last_stamp;
  epoch_ = s.epoch;  // 0 before version 4: the stamps were the scans' own
  forgotten_ = s.forgotten;
  moved_cells_.clear();
  for (size_t i = 0; i < n; ++i)
    if (std::isfinite(moved_[i])) moved_cells_.push_back(static_cast<int32_t>(i));
  stamp_.assign(n, -1);
  mark_.assign(n, 0);
  end_stamp_.assign(n, -1);
  end_index_.assign(n, 0);
  return true;
}

OccupancyGrid2D OccupancyLayers::layer(const std::vector<float>& lo) const {
  OccupancyGrid2D g;
  g.origin = origin_;
  g.resolution = options_.resolution;
  g.width = width_;
  g.height = height_;
  g.cells.resize(lo.size());
  for (size_t i = 0; i < lo.size(); ++i)
    g.cells[i] = !seen_[i] ? Cell::kUnknown : lo[i] > 0.0f ? Cell::kOccupied : Cell::kFree;
  return g;
}

}  // namespace trolleybot::world_model
