#pragma once
/// Deterministic random numbers for the simulator: std::mt19937_64 is fully
/// specified by the standard, but std's distributions are not, so the
/// conversions to uniform and Gaussian variates are our own.

#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>

#include "common/archive.h"

namespace trolleybot::hw::sim {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  /// Mixes several values into one seed (splitmix64 finaliser).
  static uint64_t mix(uint64_t a, uint64_t b) {
    uint64_t z = a + 0x9e3779b97f4a7c15ULL * (b + 1);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi].
  int uniformInt(int lo, int hi) { return lo + static_cast<int>(uniform() * (hi - lo + 1)); }
  bool bernoulli(double p) { return uniform() < p; }
  /// The stream's state (the journal): the engine's, and a spare variate.
  void save(ArchiveWriter& w) const {
    std::ostringstream os;
    os << engine_;
    w.str(os.str());
    w.f64(spare_);
    w.boolean(has_spare_);
  }
  void load(ArchiveReader& r) {
    std::istringstream is(r.str("random stream"));
    is >> engine_;
    if (!is) r.fail("a random stream's state does not parse");
    spare_ = r.f64("random stream spare");
    has_spare_ = r.boolean("random stream spare flag");
  }
  /// Standard normal (Box–Muller; each pair of uniforms gives two variates).
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace trolleybot::hw::sim
