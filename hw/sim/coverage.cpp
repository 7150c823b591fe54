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
  const double step = 0.5 * grid_.resolution();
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
    for (double t = 0.0; t <= reach; t += step) {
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
