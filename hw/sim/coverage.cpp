#include "hw/sim/coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::hw::sim {

CoverageTracker::CoverageTracker(const World& world, double resolution)
    : grid_(world, resolution, /*with_trolleys=*/false) {
  reachable_ = grid_.componentOf(world.start.position());
  reachable_cells_ = static_cast<size_t>(std::count(reachable_.begin(), reachable_.end(), 1));
  seen_.assign(reachable_.size(), 0);
}

double CoverageTracker::fractionOf(const std::vector<uint8_t>& mask) const {
  size_t total = 0, seen = 0;
  for (size_t i = 0; i < mask.size() && i < seen_.size(); ++i) {
    if (!mask[i] || !reachable_[i]) continue;  // the free floor across a thin wall is not this floor
    ++total;
    seen += seen_[i] ? 1 : 0;
  }
  return total ? static_cast<double>(seen) / total : 0.0;
}

void CoverageTracker::observe(const RayCaster& caster, const Vec2& o, double z, double range, int rays, double stamp) {
  for (int k = 0; k < rays; ++k) {
    const double a = 2.0 * M_PI * k / rays;
    const Vec2 d(std::cos(a), std::sin(a));
    caster.intervals(o, d, range, &scratch_);
    double reach = range;
    for (const auto& iv : scratch_) {
      if (iv.trolley >= 0) continue;  // trolleys are see-through baskets
      if (iv.z_min <= z && iv.z_max >= z) {
        reach = std::min(reach, iv.t_in);
        break;
      }
    }
    markRay(o, d, reach);
  }
  series_.push_back({stamp, fraction()});
}

void CoverageTracker::observeReaches(const Vec2& o, double yaw, const std::vector<float>& reach, double stamp) {
  const size_t rays = reach.size();
  for (size_t k = 0; k < rays; ++k) {
    const double a = yaw + 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(rays);
    markRay(o, Vec2(std::cos(a), std::sin(a)), reach[k]);
  }
  series_.push_back({stamp, fraction()});
}

void CoverageTracker::markRay(const Vec2& o, const Vec2& d, double reach) {
  // Every cell the segment [o, o + reach·d] passes through, once each
  // (Amanatides & Woo 1987 grid traversal).
  const double res = grid_.resolution();
  const int nx = grid_.nx(), ny = grid_.ny();
  const Vec2 g = (o - grid_.origin()) / res;  // in cells
  int x = static_cast<int>(std::floor(g.x())), y = static_cast<int>(std::floor(g.y()));
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dtx = d.x() != 0.0 ? res / std::abs(d.x()) : inf, dty = d.y() != 0.0 ? res / std::abs(d.y()) : inf;
  double tx = d.x() != 0.0 ? ((sx > 0 ? x + 1 - g.x() : g.x() - x) * res) / std::abs(d.x()) : inf;
  double ty = d.y() != 0.0 ? ((sy > 0 ? y + 1 - g.y() : g.y() - y) * res) / std::abs(d.y()) : inf;
  double t = 0.0;
  while (t <= reach && x >= 0 && y >= 0 && x < nx && y < ny) {
    const size_t c = static_cast<size_t>(y) * nx + x;
    if (reachable_[c] && !seen_[c]) {
      seen_[c] = 1;
      ++seen_cells_;
    }
    if (tx < ty) {
      t = tx;
      tx += dtx;
      x += sx;
    } else {
      t = ty;
      ty += dty;
      y += sy;
    }
  }
}

void CoverageTracker::save(ArchiveWriter& w) const {
  w.section("coverage");
  w.pods(seen_);
  w.u64(series_.size());
  for (const auto& [t, f] : series_) {
    w.f64(t);
    w.f64(f);
  }
}

void CoverageTracker::load(ArchiveReader& r) {
  r.section("coverage");
  std::vector<uint8_t> seen = r.pods<uint8_t>("seen cells");
  if (seen.size() != seen_.size())
    r.fail(std::to_string(seen.size()) + " coverage cells saved, the world has " + std::to_string(seen_.size()));
  seen_cells_ = 0;
  for (size_t i = 0; i < seen.size(); ++i) {
    seen[i] = seen[i] && reachable_[i] ? 1 : 0;
    seen_cells_ += seen[i];
  }
  seen_ = std::move(seen);
  const uint64_t n = r.count("coverage series", 16);
  series_.clear();
  for (uint64_t i = 0; i < n; ++i) {
    const double t = r.finite("coverage time"), f = r.finite("coverage fraction");
    series_.push_back({t, f});
  }
}

}  // namespace trolleybot::hw::sim
