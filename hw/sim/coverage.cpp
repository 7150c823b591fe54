#include "hw/sim/coverage.h"

#include <algorithm>
#include <cmath>

namespace trolleybot::hw::sim {

CoverageTracker::CoverageTracker(const World& world, double resolution)
    : grid_(world, resolution, /*with_trolleys=*/false) {
  reachable_ = grid_.componentOf(world.start.position());
  reachable_cells_ = static_cast<size_t>(std::count(reachable_.begin(), reachable_.end(), 1));
  seen_.assign(reachable_.size(), 0);
}

void CoverageTracker::observe(const RayCaster& caster, const Vec2& o, double z, double range, int rays, double stamp) {
  std::vector<double> headings(rays), reach(rays, range);
  for (int k = 0; k < rays; ++k) {
    headings[k] = 2.0 * M_PI * k / rays;
    caster.intervals(o, Vec2(std::cos(headings[k]), std::sin(headings[k])), range, &scratch_);
    for (const auto& iv : scratch_) {
      if (iv.trolley >= 0) continue;  // trolleys are see-through baskets
      if (iv.z_min <= z && iv.z_max >= z) {
        reach[k] = std::min(reach[k], iv.t_in);
        break;
      }
    }
  }
  observeRays(o, headings, reach, stamp);
}

void CoverageTracker::observeRays(const Vec2& o, const std::vector<double>& headings, const std::vector<double>& reach,
                                  double stamp) {
  const double step = 0.5 * grid_.resolution();
  for (size_t k = 0; k < headings.size() && k < reach.size(); ++k) {
    const Vec2 d(std::cos(headings[k]), std::sin(headings[k]));
    for (double t = 0.0; t <= reach[k]; t += step) {
      const int c = grid_.cellIndex(o + t * d);
      if (c < 0) break;
      if (reachable_[c] && !seen_[c]) {
        seen_[c] = 1;
        ++seen_cells_;
      }
    }
  }
  series_.push_back({stamp, fraction()});
}

}  // namespace trolleybot::hw::sim
