#include "skills/planning/distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::skills {

namespace {

/// 1D squared distance transform of f (Felzenszwalb & Huttenlocher): d[q] =
/// min_p (q - p)² + f[p], by the lower envelope of the parabolas rooted at
/// the finite entries of f.
void edt1d(const std::vector<double>& f, std::vector<double>* d, std::vector<int>* v, std::vector<double>* z) {
  const int n = static_cast<int>(f.size());
  const double inf = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == inf) continue;
    if (k < 0) {
      k = 0;
      (*v)[0] = q;
      (*z)[0] = -inf;
      (*z)[1] = inf;
      continue;
    }
    double s = 0.0;
    for (;;) {  // z[0] = -inf ends the loop at k = 0 at the latest
      const int p = (*v)[k];
      s = ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
      if (s > (*z)[k]) break;
      --k;
    }
    ++k;
    (*v)[k] = q;
    (*z)[k] = s;
    (*z)[k + 1] = inf;
  }
  if (k < 0) {
    std::fill(d->begin(), d->end(), inf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while ((*z)[j + 1] < q) ++j;
    const int p = (*v)[j];
    (*d)[q] = static_cast<double>(q - p) * (q - p) + f[p];
  }
}

}  // namespace

DistanceField::DistanceField(const OccupancyGrid2D& grid, bool unknown_blocks)
    : origin_(grid.origin), res_(grid.resolution), width_(grid.width), height_(grid.height) {
  const size_t n = static_cast<size_t>(width_) * height_;
  blocked_.assign(n, 0);
  dist_.assign(n, 0.0f);
  if (n == 0) return;
  const double inf = std::numeric_limits<double>::infinity();
  // The grid's border counts as blocked: pad one cell of obstacle around it.
  const int W = width_ + 2, H = height_ + 2;
  std::vector<double> f(static_cast<size_t>(W) * H, inf);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      bool b = x == 0 || y == 0 || x == W - 1 || y == H - 1;
      if (!b) {
        const Cell c = grid.cells[static_cast<size_t>(y - 1) * width_ + (x - 1)];
        b = c == Cell::kOccupied || (unknown_blocks && c == Cell::kUnknown);
        blocked_[static_cast<size_t>(y - 1) * width_ + (x - 1)] = b;
      }
      if (b) f[static_cast<size_t>(y) * W + x] = 0.0;
    }
  const int m = std::max(W, H);
  std::vector<double> in(m), out(m), z(m + 1);
  std::vector<int> v(m);
  // Columns, then rows.
  for (int x = 0; x < W; ++x) {
    in.resize(H);
    out.resize(H);
    for (int y = 0; y < H; ++y) in[y] = f[static_cast<size_t>(y) * W + x];
    edt1d(in, &out, &v, &z);
    for (int y = 0; y < H; ++y) f[static_cast<size_t>(y) * W + x] = out[y];
  }
  for (int y = 0; y < H; ++y) {
    in.assign(f.begin() + static_cast<long>(y) * W, f.begin() + static_cast<long>(y + 1) * W);
    out.resize(W);
    edt1d(in, &out, &v, &z);
    std::copy(out.begin(), out.end(), f.begin() + static_cast<long>(y) * W);
  }
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const double d = std::sqrt(f[static_cast<size_t>(y + 1) * W + (x + 1)]) * res_;
      dist_[static_cast<size_t>(y) * width_ + x] = static_cast<float>(std::max(0.0, d - 0.5 * res_));
    }
}

double DistanceField::clearance(const Vec2& p) const {
  if (width_ == 0 || !std::isfinite(p.x()) || !std::isfinite(p.y())) return 0.0;
  const double gx = (p.x() - origin_.x()) / res_ - 0.5, gy = (p.y() - origin_.y()) / res_ - 0.5;
  const int cx = static_cast<int>(std::floor(gx + 0.5)), cy = static_cast<int>(std::floor(gy + 0.5));
  if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_ || blocked(cx, cy)) return 0.0;
  // Bilinear between the four surrounding cell centres (clamped at the edge).
  const int x0 = std::clamp(static_cast<int>(std::floor(gx)), 0, width_ - 1),
            y0 = std::clamp(static_cast<int>(std::floor(gy)), 0, height_ - 1);
  const int x1 = std::min(x0 + 1, width_ - 1), y1 = std::min(y0 + 1, height_ - 1);
  const double tx = std::clamp(gx - x0, 0.0, 1.0), ty = std::clamp(gy - y0, 0.0, 1.0);
  const double a = cellClearance(x0, y0), b = cellClearance(x1, y0), c = cellClearance(x0, y1),
               d = cellClearance(x1, y1);
  return (1 - ty) * ((1 - tx) * a + tx * b) + ty * ((1 - tx) * c + tx * d);
}

}  // namespace trolleybot::skills
