// The range image and the angle matrix M_θ (paper Sec. III-A, after
// Bogoslavskyi & Stachniss): the first stage of CloudSegmenter::segment().

#include <algorithm>
#include <cmath>

#include "world_model/segmentation_stages.h"

namespace trolleybot::world_model::segmentation {

namespace {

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

}  // namespace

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

int fillRangeImage(const Scan& scan, RangeImage* im_out, SegmentedScan* out, float* farthest) {
  RangeImage& im = *im_out;
  const size_t N = static_cast<size_t>(scan.rows) * static_cast<size_t>(scan.cols);
  im.rows = scan.rows;
  im.cols = scan.cols;
  im.valid.assign(N, 0);
  im.x.assign(N, 0.0f);
  im.y.assign(N, 0.0f);
  im.z.assign(N, 0.0f);
  im.d.assign(N, 0.0f);
  int valid_count = 0;
  *farthest = 0.0f;
  const ScanToMap to_map(scan);
  for (size_t i = 0; i < N; ++i) {
    const float rg = scan.range[i];
    const auto& p = scan.points[i];
    const bool finite = std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
    if (rg == 0.0f && !finite) continue;  // no return
    if (!std::isfinite(rg) || rg <= 0.0f || !finite || p.squaredNorm() < 1e-12f) {
      ++out->invalid_points;
      continue;
    }
    im.valid[i] = 1;
    const Eigen::Vector3d m = to_map(p);
    im.x[i] = static_cast<float>(m.x());
    im.y[i] = static_cast<float>(m.y());
    im.z[i] = static_cast<float>(m.z());
    im.d[i] = std::hypot(p.x(), p.y());
    ++valid_count;
    *farthest = std::max(*farthest, im.d[i]);
  }
  return valid_count;
}

}  // namespace trolleybot::world_model::segmentation
