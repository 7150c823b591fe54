#include "hw/sim/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::hw::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

RayCaster::RayCaster(const World& world, double cell_size) : world_(world), cell_(cell_size) {
  solids_.reserve(world.solids.size());
  for (const auto& p : world.solids) solids_.push_back({&p, std::cos(p.yaw), std::sin(p.yaw)});
  origin_ = world.bounds_min;
  const Vec2 ext = world.bounds_max - world.bounds_min;
  nx_ = std::max(1, static_cast<int>(std::ceil(ext.x() / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(ext.y() / cell_)));
  cells_.assign(static_cast<size_t>(nx_) * ny_, {});
  for (size_t i = 0; i < world.solids.size(); ++i) {
    const Polygon2 fp = world.solids[i].footprint();
    Vec2 lo = fp[0], hi = fp[0];
    for (const auto& v : fp) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const int x0 = std::clamp(static_cast<int>(std::floor((lo.x() - origin_.x()) / cell_)), 0, nx_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((hi.x() - origin_.x()) / cell_)), 0, nx_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((lo.y() - origin_.y()) / cell_)), 0, ny_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((hi.y() - origin_.y()) / cell_)), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells_[static_cast<size_t>(y) * nx_ + x].push_back(static_cast<int>(i));
  }
  stamp_.assign(world.solids.size(), 0);
}

void RayCaster::setMovable(std::vector<Prism> parts) {
  movable_ = std::move(parts);
  movable_solids_.clear();
  for (const auto& p : movable_) movable_solids_.push_back({&p, std::cos(p.yaw), std::sin(p.yaw)});
}

bool RayCaster::intersect(const Solid& solid, const Vec2& o, const Vec2& d, double* t_in, double* t_out) const {
  const Prism& p = *solid.prism;
  const Vec2 w = o - p.center;
  if (p.shape == Prism::Shape::kCylinder) {
    const double b = d.dot(w);
    const double c = w.squaredNorm() - p.radius * p.radius;
    const double disc = b * b - c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    *t_in = -b - sq;
    *t_out = -b + sq;
    return true;
  }
  // Slab test in the box frame.
  const double ox = solid.c * w.x() + solid.s * w.y();
  const double oy = -solid.s * w.x() + solid.c * w.y();
  const double dx = solid.c * d.x() + solid.s * d.y();
  const double dy = -solid.s * d.x() + solid.c * d.y();
  double lo = -kInf, hi = kInf;
  const double hx = p.half_extent.x(), hy = p.half_extent.y();
  if (std::abs(dx) < 1e-12) {
    if (std::abs(ox) > hx) return false;
  } else {
    double a = (-hx - ox) / dx, b = (hx - ox) / dx;
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  if (std::abs(dy) < 1e-12) {
    if (std::abs(oy) > hy) return false;
  } else {
    double a = (-hy - oy) / dy, b = (hy - oy) / dy;
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  if (lo > hi) return false;
  *t_in = lo;
  *t_out = hi;
  return true;
}

void RayCaster::collect(const Solid& solid, const Vec2& o, const Vec2& d, double max_d,
                        std::vector<RayInterval>* out) const {
  double t0, t1;
  if (!intersect(solid, o, d, &t0, &t1)) return;
  if (t1 <= 0.0 || t0 >= max_d) return;
  const Prism& p = *solid.prism;
  out->push_back({std::max(0.0, t0), t1, p.z_min, p.z_max, p.label, p.trolley});
}

void RayCaster::intervals(const Vec2& o, const Vec2& d, double max_d, std::vector<RayInterval>* out) const {
  out->clear();
  if (++stamp_counter_ == 0) {  // wrapped: reset the stamps
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    stamp_counter_ = 1;
  }
  // Amanatides–Woo traversal of the grid cells the ray crosses, clipped to the grid.
  const Vec2 rel = (o - origin_) / cell_;
  const Vec2 grid_max(nx_, ny_);
  double t_enter = 0.0, t_exit = max_d / cell_;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (rel[k] < 0.0 || rel[k] >= grid_max[k]) t_exit = -1.0;
    } else {
      double a = (0.0 - rel[k]) / d[k], b = (grid_max[k] - rel[k]) / d[k];
      if (a > b) std::swap(a, b);
      t_enter = std::max(t_enter, a);
      t_exit = std::min(t_exit, b);
    }
  }
  if (t_enter <= t_exit) {
    const Vec2 start = rel + (t_enter + 1e-9) * d;
    int cx = std::clamp(static_cast<int>(std::floor(start.x())), 0, nx_ - 1);
    int cy = std::clamp(static_cast<int>(std::floor(start.y())), 0, ny_ - 1);
    const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
    const double inv_x = std::abs(d.x()) > 1e-12 ? 1.0 / std::abs(d.x()) : kInf;
    const double inv_y = std::abs(d.y()) > 1e-12 ? 1.0 / std::abs(d.y()) : kInf;
    double next_x = (d.x() > 0 ? (cx + 1 - rel.x()) : (rel.x() - cx)) * inv_x;
    double next_y = (d.y() > 0 ? (cy + 1 - rel.y()) : (rel.y() - cy)) * inv_y;
    for (;;) {
      for (int id : cells_[static_cast<size_t>(cy) * nx_ + cx]) {
        if (stamp_[id] == stamp_counter_) continue;
        stamp_[id] = stamp_counter_;
        collect(solids_[id], o, d, max_d, out);
      }
      const double t_next = std::min(next_x, next_y);
      if (t_next > t_exit) break;
      if (next_x < next_y) {
        cx += step_x;
        next_x += inv_x;
        if (cx < 0 || cx >= nx_) break;
      } else {
        cy += step_y;
        next_y += inv_y;
        if (cy < 0 || cy >= ny_) break;
      }
    }
  }
  for (const auto& s : movable_solids_) {
    const double r = s.prism->boundingRadius();
    const Vec2 w = s.prism->center - o;
    const double along = w.dot(d);
    if (along < -r || along > max_d + r) continue;
    if (std::abs(w.x() * d.y() - w.y() * d.x()) > r) continue;
    collect(s, o, d, max_d, out);
  }
  std::sort(out->begin(), out->end(), [](const RayInterval& a, const RayInterval& b) { return a.t_in < b.t_in; });
}

void RayCaster::ceilingSpans(const Vec2& o, const Vec2& d, double max_d, std::vector<CeilingSpan>* out) const {
  out->clear();
  if (world_.ceiling_regions.empty()) {
    out->push_back({0.0, max_d, world_.default_ceiling});
    return;
  }
  double cuts[64];
  int n = 0;
  cuts[n++] = 0.0;
  std::vector<double> extra;
  for (const auto& region : world_.ceiling_regions) {
    const auto& poly = region.polygon;
    for (size_t i = 0, m = poly.size(); i < m; ++i) {
      const double t = raySegmentIntersection(o, d, poly[i], poly[(i + 1) % m]);
      if (t > 0.0 && t < max_d) {
        if (n < 63)
          cuts[n++] = t;
        else
          extra.push_back(t);
      }
    }
  }
  std::vector<double> all(cuts, cuts + n);
  all.insert(all.end(), extra.begin(), extra.end());
  all.push_back(max_d);
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i + 1 < all.size(); ++i) {
    const double t0 = all[i], t1 = all[i + 1];
    if (t1 - t0 < 1e-9) continue;
    const double h = world_.ceilingAt(o + 0.5 * (t0 + t1) * d);
    if (!out->empty() && out->back().height == h)
      out->back().t1 = t1;
    else
      out->push_back({t0, t1, h});
  }
}

RayHit RayCaster::firstHit(const std::vector<RayInterval>& intervals, const std::vector<CeilingSpan>& ceiling,
                           double z0, double slope, double max_d, int ignore_trolley) {
  RayHit best;
  best.distance = max_d;
  auto take = [&](double d, PointClass label, int trolley) {
    if (d < best.distance || (!best.hit && d <= best.distance)) {
      best.hit = true;
      best.distance = d;
      best.label = label;
      best.trolley = trolley;
    }
  };
  if (slope < 0.0) {
    const double d = z0 / -slope;
    if (d <= max_d) take(d, PointClass::kFloor, -1);
  }
  for (const auto& span : ceiling) {
    if (span.t0 >= best.distance) break;
    const double z_at_t0 = z0 + slope * span.t0;
    if (z_at_t0 >= span.height) {  // the vertical face where the ceiling steps down
      take(span.t0, PointClass::kCeiling, -1);
      break;
    }
    if (slope > 0.0) {
      const double d = (span.height - z0) / slope;
      if (d < span.t1) {
        take(d, PointClass::kCeiling, -1);
        break;
      }
    }
  }
  for (const auto& iv : intervals) {
    if (iv.t_in >= best.distance) break;
    if (iv.trolley >= 0 && iv.trolley == ignore_trolley) continue;
    double lo = iv.t_in, hi = iv.t_out;
    if (slope == 0.0) {
      if (z0 < iv.z_min || z0 > iv.z_max) continue;
    } else {
      double a = (iv.z_min - z0) / slope, b = (iv.z_max - z0) / slope;
      if (a > b) std::swap(a, b);
      lo = std::max(lo, a);
      hi = std::min(hi, b);
    }
    if (lo <= hi) take(lo, iv.label, iv.trolley);
  }
  best.z = z0 + slope * best.distance;
  return best;
}

RayHit RayCaster::cast(const Eigen::Vector3d& origin, double azimuth, double elevation, double max_range) const {
  const Vec2 o(origin.x(), origin.y());
  const Vec2 d(std::cos(azimuth), std::sin(azimuth));
  const double max_d = max_range * std::cos(elevation);
  std::vector<RayInterval> iv;
  std::vector<CeilingSpan> cs;
  intervals(o, d, max_d, &iv);
  ceilingSpans(o, d, max_d, &cs);
  return firstHit(iv, cs, origin.z(), std::tan(elevation), max_d);
}

void RayCaster::query(const Vec2& lo, const Vec2& hi, std::vector<const Prism*>* out) const {
  out->clear();
  if (++stamp_counter_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    stamp_counter_ = 1;
  }
  const int x0 = std::clamp(static_cast<int>(std::floor((lo.x() - origin_.x()) / cell_)), 0, nx_ - 1);
  const int x1 = std::clamp(static_cast<int>(std::floor((hi.x() - origin_.x()) / cell_)), 0, nx_ - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor((lo.y() - origin_.y()) / cell_)), 0, ny_ - 1);
  const int y1 = std::clamp(static_cast<int>(std::floor((hi.y() - origin_.y()) / cell_)), 0, ny_ - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      for (int id : cells_[static_cast<size_t>(y) * nx_ + x]) {
        if (stamp_[id] == stamp_counter_) continue;
        stamp_[id] = stamp_counter_;
        out->push_back(solids_[id].prism);
      }
  for (const auto& p : movable_) {
    const double r = p.boundingRadius();
    if (p.center.x() + r < lo.x() || p.center.x() - r > hi.x() || p.center.y() + r < lo.y() ||
        p.center.y() - r > hi.y())
      continue;
    out->push_back(&p);
  }
}

}  // namespace trolleybot::hw::sim
