#include "world_model/cloud_segmenter.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"

namespace trolleybot::world_model {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace

// ------------------------------------------------------------------ CeilingMap

CeilingMap::CeilingMap(const Vec2& origin, double cell, int nx, int ny)
    : origin_(origin), cell_(cell), nx_(nx), ny_(ny), h_(static_cast<size_t>(nx) * ny, std::nanf("")) {}

void CeilingMap::setCell(int ix, int iy, double h) {
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return;
  float& v = h_[static_cast<size_t>(iy) * nx_ + ix];
  if (std::isnan(v)) ++known_;
  v = static_cast<float>(h);
}

void CeilingMap::fillUnknown() {
  if (known_ == 0 || known_ == static_cast<int>(h_.size())) return;
  // Multi-source BFS from the known cells: each unknown cell takes its nearest.
  std::deque<int> q;
  for (size_t i = 0; i < h_.size(); ++i)
    if (!std::isnan(h_[i])) q.push_back(static_cast<int>(i));
  while (!q.empty()) {
    const int c = q.front();
    q.pop_front();
    const int x = c % nx_, y = c / nx_;
    const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
    for (const auto& n : nb) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= nx_ || n[1] >= ny_) continue;
      const int j = n[1] * nx_ + n[0];
      if (std::isnan(h_[j])) {
        h_[j] = h_[c];
        q.push_back(j);
      }
    }
  }
}

double CeilingMap::heightAt(const Vec2& p) const {
  if (known_ == 0) return fallback;
  const int ix = static_cast<int>(std::floor((p.x() - origin_.x()) / cell_));
  const int iy = static_cast<int>(std::floor((p.y() - origin_.y()) / cell_));
  const int cx = std::clamp(ix, 0, nx_ - 1), cy = std::clamp(iy, 0, ny_ - 1);
  const float v = h_[static_cast<size_t>(cy) * nx_ + cx];
  return std::isnan(v) ? fallback : v;
}

// ------------------------------------------------------------------- options

bool CloudSegmenterOptions::isValid(std::string* why) const {
  return ground_ceiling.isValid(why) && wall_separator.isValid(why);
}

CloudSegmenter::CloudSegmenter(const CloudSegmenterOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("cloud segmenter options", why);
}

// ----------------------------------------------------------------- segmenter

namespace {

/// Alg. 1 state on the range image.
struct RangeImage {
  int rows = 0, cols = 0;
  std::vector<uint8_t> valid;
  std::vector<float> x, y;   // map frame [m]
  std::vector<float> z;      // height above the floor [m]
  std::vector<float> d;      // horizontal distance from the sensor [m]
  /// M_θ, kept as its tangent |dz/dd| (what the BFS compares and multiplies
  /// with): NaN undefined, kMixedWindow where the window spans two surfaces.
  std::vector<float> slope;
  int idx(int r, int c) const { return r * cols + c; }
};

/// One column of the range image, contiguous (the fits walk along columns).
struct Column {
  const uint8_t* valid;
  const float* z;
  const float* d;
};

/// fitSlope's answer for a window that spans two surfaces (steeper than any
/// real slope, so never flat).
constexpr float kMixedWindow = std::numeric_limits<float>::max();
/// tan 60°: steeper than this is a vertical surface for the field-of-view cut.
constexpr float kSteep = 1.7320508f;

/// Running sums of a window's (d, z) for an incremental principal-axis fit.
struct LineSums {
  double n = 0, d = 0, z = 0, dd = 0, zz = 0, dz = 0;
  void add(double x, double y) {
    n += 1;
    d += x;
    z += y;
    dd += x * x;
    zz += y * y;
    dz += x * y;
  }
  void remove(double x, double y) {
    n -= 1;
    d -= x;
    z -= y;
    dd -= x * x;
    zz -= y * y;
    dz -= x * y;
  }
  // Central second moments times n (no division).
  void moments(double* sdd, double* szz, double* sdz) const {
    *sdd = std::max(0.0, n * dd - d * d);
    *szz = std::max(0.0, n * zz - z * z);
    *sdz = n * dz - d * z;
  }
  /// Whether the rms distance of the points from their principal axis
  /// exceeds `max_rms`: the smaller eigenvalue λ of the scatter matrix S is
  /// n·rms², and λ > t exactly when S − t·I is positive definite, which needs
  /// neither a square root nor a division (S is kept times n, so t is too).
  bool rmsAbove(double max_rms) const {
    double a, b, c;
    moments(&a, &b, &c);
    const double t = max_rms * max_rms * n * n;
    return a > t && (a - t) * (b - t) > c * c;
  }
  /// |tan| of the principal axis' tilt: from its eigenvector (λ1 − b, c) or
  /// (c, λ1 − a), whichever is well conditioned.
  float slope() const {
    double a, b, c;
    moments(&a, &b, &c);
    const double h = 0.5 * (a - b), r = std::sqrt(h * h + c * c);
    if (h >= 0.0) return h + r > 0.0 ? static_cast<float>(std::abs(c) / (h + r)) : 0.0f;
    return c != 0.0 ? static_cast<float>((r - h) / std::abs(c)) : 1e6f;  // vertical
  }
};

/// M_θ at pixel r of a column (as a slope): a least-squares line z(d) through
/// the pixel and the next valid pixels of its column towards `dir` (+1: the
/// floor side), spanning at least kBaseline, continued on the other side when
/// the image edge cuts it short. Bogoslavskyi & Stachniss take the angle
/// between consecutive pixels and smooth it (Savitzky–Golay); the fit does
/// both at once and also holds at the image's edge rows, where 1 cm of range
/// noise on 5 cm pixel spacing would otherwise read as a tilt. NaN when the
/// column has too few valid pixels.
float fitSlope(const Column& col, int R, int r, int dir, double max_residual, float two_point_max) {
  constexpr float kBaseline2 = 0.2f * 0.2f;     // [m²] wanted span of the window, squared
  constexpr float kMinBaseline2 = 0.1f * 0.1f;  // [m²] shortest span that is still trusted, squared
  constexpr int kMaxRows = 5;
  // Most windows lie on one surface: the first attempt tests the residual
  // only once the window is complete; when that fails, the second walks it
  // again testing after every pixel, to keep the part before the other surface.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool check_each = attempt == 1;
    LineSums sums;
    // Relative to the pixel, so the sums stay well conditioned.
    sums.add(0.0, 0.0);
    float span2 = 0.0f;
    bool done = false, cut = false;
    for (int pass = 0; pass < 2 && !done; ++pass) {
      const int d = pass == 0 ? dir : -dir;  // the other side when the image edge cuts the window short
      for (int rr = r + d; rr >= 0 && rr < R && sums.n <= kMaxRows; rr += d) {
        if (!col.valid[rr]) continue;
        const float dz = col.z[rr] - col.z[r], dd = col.d[rr] - col.d[r];
        sums.add(dd, dz);
        if (check_each && sums.n >= 3 && sums.rmsAbove(max_residual)) {
          // The window ran onto another surface: keep what came before if it
          // spans enough, otherwise the pixel sits where two surfaces meet.
          sums.remove(dd, dz);
          if (span2 < kMinBaseline2) return kMixedWindow;
          done = cut = true;
          break;
        }
        span2 = dz * dz + dd * dd;
        if (sums.n >= 3 && span2 >= kBaseline2) {
          done = true;
          break;
        }
      }
    }
    if (sums.n < 2) return std::nanf("");
    if (sums.n == 2) {
      // A line through two points always fits, so their residual says
      // nothing: trusted only when they are far apart (far along a floor or
      // ceiling the rows are sparse) and clearly level; the foot of a wall a
      // few cm above the floor pixel before it is neither.
      const float t = sums.slope();
      return span2 >= kBaseline2 && t < two_point_max ? t : kMixedWindow;
    }
    if (!sums.rmsAbove(max_residual)) return sums.slope();
    if (check_each && !cut) return kMixedWindow;
  }
  return kMixedWindow;
}

/// M_θ for the whole image, stored as slopes in image->slope: fitSlope()
/// towards the floor and, where that window found too few pixels or crossed
/// onto another surface (or, above the sensor, where the pixel is a ceiling
/// corner candidate), towards the ceiling; the flatter wins (at a step edge
/// or the foot of a wall one side crosses the other surface, the other side
/// does not). Pixels at the sensor's height can be neither floor nor ceiling
/// and are skipped.
void computeSlopes(RangeImage* image, double theta_thresh, double max_residual, double sensor_z) {
  const RangeImage& im = *image;
  const int R = im.rows, C = im.cols;
  std::vector<float>& slope = image->slope;
  slope.assign(im.valid.size(), std::nanf(""));
  std::vector<uint8_t> valid(R);
  std::vector<float> z(R), d(R);
  const Column col{valid.data(), z.data(), d.data()};
  const float flat = static_cast<float>(std::tan(theta_thresh));
  const float two_point_max = static_cast<float>(std::tan(theta_thresh / 2));  // see fitSlope
  for (int c = 0; c < C; ++c) {
    for (int r = 0; r < R; ++r) {
      const int i = im.idx(r, c);
      valid[r] = im.valid[i];
      z[r] = im.z[i];
      d[r] = im.d[i];
    }
    for (int r = 0; r < R; ++r) {
      if (!valid[r] || std::abs(z[r] - sensor_z) <= 0.2) continue;
      float t = fitSlope(col, R, r, +1, max_residual, two_point_max);
      // Below the sensor only a window that crossed onto another surface (a
      // step edge) or found too few pixels is worth a second look from the
      // other side: a clean steep fit there is a wall or an obstacle side.
      // Above it, the window towards the floor of a ceiling pixel at a corner
      // runs down the wall, which can fit cleanly, so both sides are fitted.
      // (Only when the pixel above continues less steeply than 30°: on a wall
      // both windows run along the wall.)
      const bool above = z[r] > sensor_z;
      bool corner = false;
      if (above && t >= flat && t != kMixedWindow) {
        int q = r - 1;
        while (q >= 0 && !valid[q]) --q;
        corner = q >= 0 && std::abs(z[q] - z[r]) < 0.577f * std::abs(d[q] - d[r]);
      }
      if (std::isnan(t) || t == kMixedWindow || corner) {
        const float up = fitSlope(col, R, r, -1, max_residual, two_point_max);
        if (std::isnan(t) || (!std::isnan(up) && up < t)) t = up;
      }
      slope[im.idx(r, c)] = t;
    }
  }
}

/// BFS labelling of one surface family (ground: from the lowest row up;
/// ceiling: from the highest row down). Returns per-pixel cluster ids (-1 none)
/// and fills cluster sizes / mean heights / whether seeded from the edge row.
struct Clusters {
  std::vector<int> id;
  std::vector<int> size;
  std::vector<double> sum_z;
  std::vector<bool> seeded;
};

/// Fills `out` (its buffers are reused from call to call).
void labelSurface(const RangeImage& im, bool ground, double sensor_z, const GroundCeilingOptions& o, Clusters* out,
                  std::vector<int>* stack_buffer) {
  const int R = im.rows, C = im.cols;
  Clusters& cl = *out;
  cl.id.assign(im.valid.size(), -1);
  cl.size.clear();
  cl.sum_z.clear();
  cl.seeded.clear();
  const float flat = static_cast<float>(std::tan(o.theta_thresh));
  // Column edge heights h(1, c) / h(rows, c) of Eq. 1.
  std::vector<float> edge_h(C, std::nanf(""));
  std::vector<int> edge_r(C, -1);
  for (int c = 0; c < C; ++c) {
    if (ground) {
      for (int r = R - 1; r >= 0; --r)
        if (im.valid[im.idx(r, c)]) {
          edge_r[c] = r;
          break;
        }
    } else {
      for (int r = 0; r < R; ++r)
        if (im.valid[im.idx(r, c)]) {
          edge_r[c] = r;
          break;
        }
    }
    if (edge_r[c] >= 0) edge_h[c] = im.z[im.idx(edge_r[c], c)];
  }
  // Ground lies below the sensor, ceilings above it.
  auto side = [&](int i) { return ground ? im.z[i] < sensor_z - 0.2 : im.z[i] > sensor_z + 0.2; };
  auto candidate = [&](int i) {
    if (!im.valid[i] || cl.id[i] >= 0 || std::isnan(im.slope[i]) || im.slope[i] >= flat) return false;
    return side(i);
  };
  std::vector<int>& stack = *stack_buffer;
  auto grow = [&](int seed, bool from_edge) {
    const int id = static_cast<int>(cl.size.size());
    cl.size.push_back(0);
    cl.sum_z.push_back(0.0);
    cl.seeded.push_back(from_edge);
    cl.id[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      ++cl.size[id];
      cl.sum_z[id] += im.z[p];
      const int r = p / C, c = p % C;
      const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, (c + 1) % C}, {r, (c + C - 1) % C}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[0] >= R) continue;
        const int q = im.idx(n[0], n[1]);
        if (!candidate(q)) continue;
        // Continuity: the same surface rises by its own tilt, plus noise.
        const float dz = std::abs(im.z[q] - im.z[p]);
        const float dd = std::abs(im.d[q] - im.d[p]);
        if (dz > 0.02f + dd * im.slope[p]) continue;
        cl.id[q] = id;
        stack.push_back(q);
      }
    }
  };
  // Seeds at the edge row of every column (Alg. 1, lines 2-6).
  for (int c = 0; c < C; ++c) {
    const int r = edge_r[c];
    if (r < 0) continue;
    const int i = im.idx(r, c);
    // Alg. 1 seeds at the edge row whatever its tilt; the floor is expected
    // within h_thresh of z = 0.
    if (im.valid[i] && cl.id[i] < 0 && side(i) && (!ground || std::abs(im.z[i]) < o.h_thresh)) grow(i, true);
  }
  // New clusters (Eq. 1): a flat pixel within h_thresh of its column's edge
  // height starts one (a floor after a step, a ceiling past a bulkhead).
  for (int c = 0; c < C; ++c) {
    if (std::isnan(edge_h[c])) continue;
    for (int k = 0; k < R; ++k) {
      const int r = ground ? R - 1 - k : k;
      const int i = im.idx(r, c);
      // Beyond the paper: a ceiling higher than the column's first one (a
      // double-height hall seen under a lintel or past a bulkhead) may rise
      // by more than h_thresh; seen from below, a flat surface above the
      // nearest ceiling is a ceiling too. Floors keep the h_thresh band (a
      // table top is flat as well).
      const bool higher_ceiling = !ground && im.z[i] > edge_h[c];
      if (candidate(i) && (std::abs(im.z[i] - edge_h[c]) < o.h_thresh || higher_ceiling)) grow(i, false);
    }
  }
}

/// Removes small clusters and keeps those that belong with the main surface
/// (Alg. 1 RemoveSmallClusters + MergeLabels). Returns which ids survive.
std::vector<bool> keepClusters(const Clusters& cl, const GroundCeilingOptions& o, bool ground) {
  // A patch of floor seen under a table or between furniture is cut off from
  // the main floor in the image but lies at its level: merged when within
  // kSameLevel. A bench top or a trolley deck is higher and stays.
  constexpr double kSameLevel = 0.06;  // [m]
  const size_t n = cl.size.size();
  std::vector<bool> keep(n, false);
  int main = -1;
  for (size_t k = 0; k < n; ++k)
    if (cl.seeded[k] && (main < 0 || cl.size[k] > cl.size[main])) main = static_cast<int>(k);
  if (main < 0) return keep;
  const double main_h = cl.sum_z[main] / cl.size[main];
  std::vector<double> kept_levels;
  for (size_t k = 0; k < n; ++k) {
    if (!cl.seeded[k] || cl.size[k] < o.min_cluster_points) continue;
    const double h = cl.sum_z[k] / cl.size[k];
    // Edge-seeded clusters: the floor is one height band; ceilings may have
    // several. A floor patch at another level than the main floor must also
    // be large, like any new level below: the deck of a trolley right in
    // front of the robot fills the lowest rows too, 0.15 m up.
    const bool at_main_level = std::abs(h - main_h) < kSameLevel;
    const bool large_step = cl.size[k] >= cl.size[main] / 20 && std::abs(h - main_h) < o.h_thresh;
    keep[k] = !ground || at_main_level || large_step;
    if (keep[k]) kept_levels.push_back(h);
  }
  for (size_t k = 0; k < n; ++k) {
    if (cl.seeded[k]) continue;
    const double h = cl.sum_z[k] / cl.size[k];
    bool same_level = false;
    for (double l : kept_levels) same_level |= std::abs(h - l) < kSameLevel;
    // A new floor level (a step) must be large; a patch at a known level only
    // needs to be more than noise. A ceiling at a new level (the next room's,
    // seen through a door; past a bulkhead) only needs min_cluster_points: from
    // below, a flat surface above the sensor is a ceiling or an underside.
    const int new_level_points = ground ? std::max(o.min_cluster_points, cl.size[main] / 20) : o.min_cluster_points;
    const bool large = cl.size[k] >= new_level_points && (!ground || std::abs(h - main_h) < o.h_thresh);
    keep[k] = (same_level && cl.size[k] >= 3) || large;
  }
  return keep;
}

/// Where a floor or ceiling is only a strip a few pixels wide (the floor
/// between the robot and a wall it passes close to, the ceiling of a narrow
/// corridor seen in the top rows), no column window spans enough of it to fit
/// a tilt, and M_θ is undefined or mixed there. Such pixels join a kept
/// cluster they touch when they continue both the neighbour's height and the
/// cluster's mean height within twice the range noise; the second bound keeps
/// the growth from climbing a wall pixel by pixel near the robot.
void completeSurface(const RangeImage& im, bool ground, double sensor_z, const GroundCeilingOptions& o,
                     const std::vector<bool>& keep, Clusters* cl, std::vector<int>* stack_buffer) {
  // Two range-noise σ (max_fit_residual is about one).
  const float kHeightNoise = static_cast<float>(2.0 * o.max_fit_residual);
  const int R = im.rows, C = im.cols;
  auto open = [&](int q, int p) {
    if (!im.valid[q] || (cl->id[q] >= 0 && keep[cl->id[q]])) return false;
    const int id = cl->id[p];
    if (std::abs(im.z[q] - cl->sum_z[id] / cl->size[id]) > kHeightNoise) return false;
    if (ground) return im.z[q] < sensor_z - 0.2 && std::abs(im.z[q]) < o.h_thresh;
    return im.z[q] > sensor_z + 0.2;
  };
  std::vector<int>& stack = *stack_buffer;
  stack.clear();
  for (size_t i = 0; i < im.valid.size(); ++i)
    if (cl->id[i] >= 0 && keep[cl->id[i]]) stack.push_back(static_cast<int>(i));
  while (!stack.empty()) {
    const int p = stack.back();
    stack.pop_back();
    const int r = p / C, c = p % C;
    const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, (c + 1) % C}, {r, (c + C - 1) % C}};
    for (const auto& n : nb) {
      if (n[0] < 0 || n[0] >= R) continue;
      const int q = im.idx(n[0], n[1]);
      if (!open(q, p) || std::abs(im.z[q] - im.z[p]) > kHeightNoise) continue;
      cl->id[q] = cl->id[p];
      stack.push_back(q);
    }
  }
}

/// Eq. 3 on one polar profile (the distance of the wall candidate in each
/// column, +inf where there is none): counter-clockwise from the farthest
/// point, a stretch that starts with an inward jump larger than d_thresh and
/// ends with an outward one occludes the wall behind it; its columns are
/// marked in `drop`.
void markOccluders(const std::vector<float>& profile, const WallSeparatorOptions& ws, std::vector<uint8_t>* drop_out) {
  const int C = static_cast<int>(profile.size());
  std::vector<uint8_t>& drop = *drop_out;
  std::fill(drop.begin(), drop.end(), 0);
  // The layer's profile in azimuth order; an angular gap of more than a few
  // columns (nothing of this layer there: open space, or beyond range)
  // counts as a far point, so that an occluder in front of nothing is found.
  constexpr int kMaxGap = 3;
  const float kFar = std::numeric_limits<float>::infinity();
  std::vector<int> cols;      // column of each entry, -1 for a virtual far point
  std::vector<float> dist;
  int first = -1, last = -1;
  for (int col = 0; col < C; ++col) {
    if (!std::isfinite(profile[col])) continue;
    if (last >= 0 && col - last > kMaxGap) {
      cols.push_back(-1);
      dist.push_back(kFar);
    }
    if (first < 0) first = col;
    cols.push_back(col);
    dist.push_back(profile[col]);
    last = col;
  }
  if (cols.size() < 3) return;
  if (first + C - last > kMaxGap) {  // the wrap-around gap
    cols.push_back(-1);
    dist.push_back(kFar);
  }
  // Counter-clockwise from the farthest point A: a stretch that starts with
  // an inward jump (r_c - r_d > d_thresh) and ends with an outward jump
  // (r_e - r_f < -d_thresh) occludes the wall behind it. Stretches nest (a
  // pillar in front of a cabinet in front of the wall): open starts are kept
  // on a stack and each outward jump closes the innermost one.
  const size_t n = cols.size();
  const size_t a = std::max_element(dist.begin(), dist.end()) - dist.begin();
  // The outward jump is measured from the farthest point of the stretch, so
  // that one stray nearer return inside it (a ceiling pixel at the top of a
  // pillar) does not end it early.
  struct Open {
    long start;
    float farthest;
  };
  std::vector<Open> open;
  for (size_t step = 1; step <= n; ++step) {
    const size_t ip = (a + step - 1) % n, ic = (a + step) % n, in = (a + step + 1) % n;
    if (cols[ic] < 0) {
      open.clear();  // nothing is known behind a gap
      continue;
    }
    if (dist[ip] - dist[ic] > ws.d_thresh) open.push_back({static_cast<long>(step), dist[ic]});
    if (open.empty()) continue;
    open.back().farthest = std::max(open.back().farthest, dist[ic]);
    if (dist[in] - open.back().farthest > ws.d_thresh) {
      const long start = open.back().start;
      const float farthest = open.back().farthest;
      open.pop_back();
      if (!open.empty()) open.back().farthest = std::max(open.back().farthest, farthest);
      // Occluders are pillars and furniture: a stretch whose points spread
      // wider than max_occluder_width is a wall seen between two openings.
      Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
      for (long s2 = start; s2 <= static_cast<long>(step); ++s2) {
        const size_t e = (a + s2) % n;
        if (cols[e] < 0) continue;
        const double az = 2.0 * M_PI * cols[e] / C;
        const Vec2 p = dist[e] * Vec2(std::cos(az), std::sin(az));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      if ((hi - lo).norm() <= ws.max_occluder_width)
        for (long s2 = start; s2 <= static_cast<long>(step); ++s2) {
          const int col = cols[(a + s2) % n];
          if (col >= 0) drop[col] = 1;
        }
    }
  }
}

/// What segment() keeps between calls (one per thread).
struct Workspace {
  RangeImage im;
  Clusters ground, ceiling;
  std::vector<Eigen::Vector3d> env_map;
  cv::Mat binary, mask;
  std::vector<uint8_t> in_wall;
  std::vector<int> stack;
  std::vector<uint8_t> on_wall, is_contour, column_has_wall;
};

}  // namespace

SegmentedScan CloudSegmenter::segment(const Scan& scan) const {
  const auto t0 = Clock::now();
  SegmentedScan out;
  const int R = scan.rows, C = scan.cols;
  const size_t N = static_cast<size_t>(std::max(0, R)) * static_cast<size_t>(std::max(0, C));
  if (R < 2 || C < 1 || scan.points.size() != N || scan.range.size() != N) {
    out.label.assign(scan.points.size(), SegmentClass::kInvalid);
    out.invalid_points = static_cast<int>(scan.points.size());
    out.warnings.push_back("scan is not an organized cloud of at least 2 rows (rows " + std::to_string(R) + ", cols " +
                           std::to_string(C) + ", " + std::to_string(scan.points.size()) + " points)");
    return out;
  }
  out.label.assign(N, SegmentClass::kInvalid);
  if (!scan.sensor_pose.isFinite() || !std::isfinite(scan.sensor_height)) {
    out.warnings.push_back("sensor pose is not finite: scan skipped");
    out.invalid_points = static_cast<int>(N);
    return out;
  }
  const double sensor_z = scan.sensor_height;
  const GroundCeilingOptions& gc = options_.ground_ceiling;
  const WallSeparatorOptions& ws = options_.wall_separator;

  // Buffers of the size of the image live on from scan to scan: allocating
  // them afresh costs a page fault per 4 KiB every time (several ms a scan
  // on a virtual machine).
  thread_local Workspace work;
  RangeImage& im = work.im;
  im.rows = R;
  im.cols = C;
  im.valid.assign(N, 0);
  im.x.assign(N, 0.0f);
  im.y.assign(N, 0.0f);
  im.z.assign(N, 0.0f);
  im.d.assign(N, 0.0f);
  int valid_count = 0;
  float farthest = 0.0f;
  const ScanToMap to_map(scan);
  for (size_t i = 0; i < N; ++i) {
    const float rg = scan.range[i];
    const auto& p = scan.points[i];
    const bool finite = std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
    if (rg == 0.0f && !finite) continue;  // no return
    if (!std::isfinite(rg) || rg <= 0.0f || !finite || p.squaredNorm() < 1e-12f) {
      ++out.invalid_points;
      continue;
    }
    im.valid[i] = 1;
    const Eigen::Vector3d m = to_map(p);
    im.x[i] = static_cast<float>(m.x());
    im.y[i] = static_cast<float>(m.y());
    im.z[i] = static_cast<float>(m.z());
    im.d[i] = std::hypot(p.x(), p.y());
    ++valid_count;
    farthest = std::max(farthest, im.d[i]);
  }
  if (out.invalid_points > 0) out.warnings.push_back(std::to_string(out.invalid_points) + " NaN, infinite or zero points skipped");
  if (valid_count == 0) {
    out.warnings.push_back("scan has no valid points");
    out.timings.total_ms = msSince(t0);
    return out;
  }
  computeSlopes(&im, gc.theta_thresh, gc.max_fit_residual, sensor_z);
  out.timings.range_image_ms = msSince(t0);

  // Alg. 1: ground and ceiling.
  const auto t1 = Clock::now();
  Clusters& g = work.ground;
  labelSurface(im, true, sensor_z, gc, &g, &work.stack);
  const std::vector<bool> keep_g = keepClusters(g, gc, true);
  completeSurface(im, true, sensor_z, gc, keep_g, &g, &work.stack);
  Clusters& c = work.ceiling;
  labelSurface(im, false, sensor_z, gc, &c, &work.stack);
  const std::vector<bool> keep_c = keepClusters(c, gc, false);
  completeSurface(im, false, sensor_z, gc, keep_c, &c, &work.stack);
  // h_ceiling: each kept ceiling cluster's mean height, on a 1 m grid around the sensor.
  // Extent of h_ceiling and of the wall image around the sensor: the farthest
  // return, within the sensor's range when that is known, and never more
  // than kMaxExtent (a scan with a bogus range or stray far points must not
  // ask for a gigapixel image); points beyond it are simply not projected.
  constexpr double kMaxExtent = 100.0;  // [m]
  double range = std::min<double>(farthest + 0.5, kMaxExtent);
  if (std::isfinite(scan.max_range) && scan.max_range > 0) range = std::min(range, scan.max_range);
  range = std::max(range, 1.0);
  const Vec2 s = scan.sensor_pose.position();
  const int cells = static_cast<int>(std::ceil(2 * range)) + 2;
  out.h_ceiling = CeilingMap(s - Vec2(range + 1, range + 1), 1.0, cells, cells);
  std::vector<double> level_h(c.size.size(), 0.0);
  for (size_t k = 0; k < c.size.size(); ++k)
    if (keep_c[k]) {
      level_h[k] = c.sum_z[k] / c.size[k];
      out.h_ceiling.levels.push_back(level_h[k]);
    }
  std::sort(out.h_ceiling.levels.begin(), out.h_ceiling.levels.end());
  double ceiling_sum = 0.0;
  int ceiling_n = 0;
  out.env.reserve(valid_count);
  for (size_t i = 0; i < N; ++i) {
    if (!im.valid[i]) continue;
    if (g.id[i] >= 0 && keep_g[g.id[i]]) {
      out.label[i] = SegmentClass::kGround;
    } else if (c.id[i] >= 0 && keep_c[c.id[i]]) {
      out.label[i] = SegmentClass::kCeiling;
      const Eigen::Vector3d m(im.x[i], im.y[i], im.z[i]);
      const int ix = static_cast<int>(std::floor(m.x() - (s.x() - range - 1)));
      const int iy = static_cast<int>(std::floor(m.y() - (s.y() - range - 1)));
      out.h_ceiling.setCell(ix, iy, level_h[c.id[i]]);
      ceiling_sum += level_h[c.id[i]];
      ++ceiling_n;
    } else {
      out.env.push_back(static_cast<int>(i));
    }
  }
  out.h_ceiling.fallback = ceiling_n ? ceiling_sum / ceiling_n : 3.0;
  if (ceiling_n == 0) out.warnings.push_back("no ceiling found: h_ceiling falls back to 3 m");
  out.h_ceiling.fillUnknown();
  out.timings.ground_ceiling_ms = msSince(t1);

  // Eq. 2: P_contour; Eq. 3: per layer, the polar scan removes occluders.
  const auto t2 = Clock::now();
  std::vector<Eigen::Vector3d>& env_map = work.env_map;
  env_map.resize(out.env.size());
  for (size_t k = 0; k < out.env.size(); ++k) {
    const int i = out.env[k];
    env_map[k] = Eigen::Vector3d(im.x[i], im.y[i], im.z[i]);
  }
  std::vector<int> contour0;  // indices into env
  int max_layer = 0;
  std::vector<int> layer_of;
  // A vertical surface that fills the top beam of its column while still
  // below λ1·h_ceiling is cut off by the field of view, not by its own top:
  // near the robot a ±45° LiDAR never sees a wall's upper part. Such a top
  // pixel stands in for the wall above it (assumption 1 with the sensor's
  // view), in the layer just above λ1·h_ceiling.
  std::vector<int> top_env(C, -1);
  for (size_t k = 0; k < out.env.size(); ++k) {
    const int i = out.env[k], r = i / C, c = i % C;
    if (r <= 1 && top_env[c] < 0) {
      bool first = true;
      for (int rr = 0; rr < r; ++rr) first &= !im.valid[im.idx(rr, c)];
      if (first) top_env[c] = static_cast<int>(k);
    }
  }
  for (size_t k = 0; k < out.env.size(); ++k) {
    const double h = out.h_ceiling.heightAt(env_map[k].head<2>());
    const int i = out.env[k];
    const bool fov_cut = top_env[i % C] == static_cast<int>(k) &&
                         !std::isnan(im.slope[i]) && im.slope[i] > kSteep && env_map[k].z() > sensor_z;
    if (env_map[k].z() > ws.lambda1 * h || fov_cut) {
      contour0.push_back(static_cast<int>(k));
      const double z = fov_cut ? std::max(env_map[k].z(), ws.lambda1 * h + 1e-3) : env_map[k].z();
      const int layer = static_cast<int>(z / ws.layer_height);
      layer_of.push_back(layer);
      max_layer = std::max(max_layer, layer);
    }
  }
  std::vector<uint8_t> removed(contour0.size(), 0);
  {
    std::vector<float> profile(C);
    std::vector<uint8_t> drop(C);
    // Per height layer: the nearest point of the layer in every column is the
    // layer's polar profile.
    std::vector<std::vector<int>> by_layer(max_layer + 1);
    for (size_t k = 0; k < contour0.size(); ++k) by_layer[layer_of[k]].push_back(static_cast<int>(k));
    for (const auto& members : by_layer) {
      if (members.size() < 3) continue;
      std::fill(profile.begin(), profile.end(), std::numeric_limits<float>::infinity());
      for (int k : members) {
        const int col = out.env[contour0[k]] % C;
        profile[col] = std::min(profile[col], im.d[out.env[contour0[k]]]);
      }
      markOccluders(profile, ws, &drop);
      for (int k : members)
        if (drop[out.env[contour0[k]] % C]) removed[k] = 1;
    }
    // Per beam row as well: a layer's nearest point per column hides what lies
    // behind it in the same column (a pillar in the next room seen through a
    // door, under the wall above the door), one beam sees each of them alone.
    if (ws.row_polar_scan) {
      std::vector<std::vector<int>> by_row(R);
      for (size_t k = 0; k < contour0.size(); ++k) by_row[out.env[contour0[k]] / C].push_back(static_cast<int>(k));
      for (const auto& members : by_row) {
        if (members.size() < 3) continue;
        // The whole beam row is the profile (a nearer return below λ1·h_ceiling
        // or a ceiling return is what the beam saw beside the candidate).
        const int row = out.env[contour0[members[0]]] / C;
        for (int col = 0; col < C; ++col) {
          const int i = im.idx(row, col);
          profile[col] = im.valid[i] ? im.d[i] : std::numeric_limits<float>::infinity();
        }
        markOccluders(profile, ws, &drop);
        for (int k : members)
          if (drop[out.env[contour0[k]] % C]) removed[k] = 1;
      }
    }
  }
  for (size_t k = 0; k < contour0.size(); ++k)
    if (!removed[k]) out.contour.push_back(out.env[contour0[k]]);
  out.timings.contour_ms = msSince(t2);

  // Projection of P_contour, blur, dilation by the robot size, contours.
  const auto t3 = Clock::now();
  const double res = ws.image_resolution;
  const int size = static_cast<int>(std::ceil(2.0 * range / res)) + 3;
  const Vec2 origin = s - Vec2(range + res, range + res);
  auto pixel = [&](const Eigen::Vector3d& m, int* px, int* py) {
    *px = static_cast<int>(std::floor((m.x() - origin.x()) / res));
    *py = static_cast<int>(std::floor((m.y() - origin.y()) / res));
    return *px >= 0 && *py >= 0 && *px < size && *py < size;
  };
  cv::Mat& binary = work.binary;
  binary.create(size, size, CV_8UC1);
  binary.setTo(0);
  for (int i : out.contour) {
    int px, py;
    if (pixel(Eigen::Vector3d(im.x[i], im.y[i], im.z[i]), &px, &py)) binary.at<uint8_t>(py, px) = 255;
  }
  cv::Mat& mask = work.mask;
  cv::GaussianBlur(binary, mask, cv::Size(3, 3), 0.0);
  cv::threshold(mask, mask, 0, 255, cv::THRESH_BINARY);
  const int k = std::max(1, static_cast<int>(std::lround(ws.robot_size / res)) | 1);
  cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(mask, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
  auto toMap = [&](const cv::Point& q) { return Vec2(origin.x() + (q.x + 0.5) * res, origin.y() + (q.y + 0.5) * res); };
  for (size_t ci = 0; ci < contours.size(); ++ci) {
    if (hierarchy[ci][3] >= 0) continue;  // holes belong to their outer polygon
    Polygon2 poly;
    for (const auto& q : contours[ci]) poly.push_back(toMap(q));
    out.wall_polygons.push_back(std::move(poly));
  }
  out.timings.polygons_ms = msSince(t3);

  // Membership of P_env: inside a wall polygon (and not in one of its holes).
  const auto t4 = Clock::now();
  std::vector<uint8_t>& in_wall = work.in_wall;
  in_wall.assign(out.env.size(), 0);
  if (!options_.kdtree_membership) {
    for (size_t k2 = 0; k2 < out.env.size(); ++k2) {
      int px, py;
      in_wall[k2] = pixel(env_map[k2], &px, &py) && mask.at<uint8_t>(py, px) != 0;
    }
  } else if (!out.env.empty()) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(out.env.size());
    for (size_t k2 = 0; k2 < out.env.size(); ++k2) {
      // Pixel coordinates, so that the polygons can be tested as found.
      (*cloud)[k2] = pcl::PointXYZ(static_cast<float>((env_map[k2].x() - origin.x()) / res - 0.5),
                                   static_cast<float>((env_map[k2].y() - origin.y()) / res - 0.5), 0.0f);
    }
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(cloud);
    std::vector<int> found;
    std::vector<float> dist;
    for (size_t ci = 0; ci < contours.size(); ++ci) {
      if (hierarchy[ci][3] >= 0) continue;
      // Circumcircle of the polygon (centroid and farthest vertex) narrows the search.
      cv::Point2f centre(0, 0);
      for (const auto& q : contours[ci]) centre += cv::Point2f(q);
      centre *= 1.0f / contours[ci].size();
      float radius = 0.0f;
      for (const auto& q : contours[ci]) radius = std::max(radius, static_cast<float>(cv::norm(cv::Point2f(q) - centre)));
      tree.radiusSearch(pcl::PointXYZ(centre.x, centre.y, 0.0f), radius + 1.0f, found, dist);
      for (int idx : found) {
        if (in_wall[idx]) continue;
        const cv::Point2f q((*cloud)[idx].x, (*cloud)[idx].y);
        if (cv::pointPolygonTest(contours[ci], q, false) < 0) continue;
        bool in_hole = false;
        for (int h = hierarchy[ci][2]; h >= 0 && !in_hole; h = hierarchy[h][0])
          in_hole = cv::pointPolygonTest(contours[h], q, false) > 0;
        if (!in_hole) in_wall[idx] = 1;
      }
    }
  }
  // The dilation by the robot size also swallows what stands against a wall
  // (a trolley parked along it) or under one (in a doorway, below the
  // lintel). A vertical wall (assumption 3) has one distance per column and
  // runs down from its contour points to the floor (assumption 1): walking
  // down a column from the top, a pixel is on the wall while it keeps the
  // distance of the contour point above it. Something nearer is an occluder
  // in front (the wall goes on behind it); something farther is seen through
  // an opening, and the wall has ended. Columns without P_contour keep the
  // polygon's answer.
  if (ws.wall_depth_margin > 0.0) {
    const float margin = static_cast<float>(ws.wall_depth_margin);
    std::vector<uint8_t>& on_wall = work.on_wall;
    on_wall.assign(N, 0);
    std::vector<uint8_t>& is_contour = work.is_contour;
    is_contour.assign(N, 0);
    std::vector<uint8_t>& has = work.column_has_wall;
    has.assign(C, 0);
    for (int i : out.contour) {
      is_contour[i] = 1;
      has[i % C] = 1;
    }
    for (int col = 0; col < C; ++col) {
      if (!has[col]) continue;
      float wall_d = std::numeric_limits<float>::quiet_NaN();
      for (int row = 0; row < R; ++row) {
        const int i = im.idx(row, col);
        if (!im.valid[i]) continue;
        if (is_contour[i]) {
          wall_d = im.d[i];
          on_wall[i] = 1;
        } else if (std::isnan(wall_d) || im.d[i] > wall_d + margin) {
          wall_d = std::numeric_limits<float>::quiet_NaN();
        } else if (im.d[i] >= wall_d - margin) {
          wall_d = im.d[i];
          on_wall[i] = 1;
        }
      }
    }
    for (size_t k2 = 0; k2 < out.env.size(); ++k2) {
      const int i = out.env[k2];
      if (in_wall[k2] && has[i % C] && !on_wall[i]) in_wall[k2] = 0;
    }
  }
  for (size_t k2 = 0; k2 < out.env.size(); ++k2) {
    const int i = out.env[k2];
    if (in_wall[k2]) {
      out.walls.push_back(i);
      out.label[i] = SegmentClass::kWall;
    } else {
      out.non_arch.push_back(i);
      out.label[i] = SegmentClass::kNonArch;
    }
  }
  out.timings.membership_ms = msSince(t4);
  out.timings.total_ms = msSince(t0);
  return out;
}

Scan organizeCloud(const std::vector<Eigen::Vector3f>& points, const SpinningLidarModel& model,
                   const Pose2& sensor_pose, double sensor_height, double stamp) {
  Scan s;
  s.rows = model.rows;
  s.cols = model.cols;
  const size_t n = static_cast<size_t>(model.rows) * model.cols;
  s.points.assign(n, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  s.range.assign(n, 0.0f);
  s.row_elevation.resize(model.rows);
  for (int r = 0; r < model.rows; ++r)
    s.row_elevation[r] = static_cast<float>(model.vertical_fov / 2 - r * model.vertical_fov / (model.rows - 1));
  s.sensor_pose = sensor_pose;
  s.sensor_height = sensor_height;
  s.max_range = model.max_range;
  s.stamp = stamp;
  const double row_step = model.vertical_fov / (model.rows - 1);
  for (const auto& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
    const float range = p.norm();
    if (range <= 0.0f) continue;
    const double elev = std::asin(std::clamp(p.z() / range, -1.0f, 1.0f));
    const int r = static_cast<int>(std::lround((model.vertical_fov / 2 - elev) / row_step));
    if (r < 0 || r >= model.rows) continue;
    double az = std::atan2(p.y(), p.x());
    if (az < 0) az += 2 * M_PI;
    const int c = static_cast<int>(std::lround(az / (2 * M_PI) * model.cols)) % model.cols;
    const size_t i = static_cast<size_t>(r) * model.cols + c;
    if (s.range[i] == 0.0f || range < s.range[i]) {
      s.range[i] = range;
      s.points[i] = p;
    }
  }
  return s;
}

}  // namespace trolleybot::world_model
