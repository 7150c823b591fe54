#include "world_model/cloud_segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>

#include "common/errors.h"
#include "world_model/segmentation_stages.h"

namespace trolleybot::world_model {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

/// Extent of h_ceiling and of the wall image around the sensor: the farthest
/// return, within the sensor's range when that is known, and never more than
/// kMaxExtent (a scan with a bogus range or stray far points must not ask for
/// a gigapixel image); points beyond it are simply not projected.
double imageExtent(const Scan& scan, float farthest) {
  constexpr double kMaxExtent = 100.0;  // [m]
  double extent = std::min<double>(farthest + 0.5, kMaxExtent);
  if (std::isfinite(scan.max_range) && scan.max_range > 0) extent = std::min(extent, scan.max_range);
  return std::max(extent, 1.0);
}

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

CloudSegmenter::CloudSegmenter(const CloudSegmenterOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("cloud segmenter options", why);
}

// ----------------------------------------------------------------- segmenter

SegmentedScan CloudSegmenter::segment(const Scan& scan) const {
  using namespace segmentation;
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
  const GroundCeilingOptions& gc = options_.ground_ceiling;
  const WallSeparatorOptions& ws = options_.wall_separator;
  // Buffers of the size of the image live on from scan to scan: allocating
  // them afresh costs a page fault per 4 KiB every time (several ms a scan
  // on a virtual machine).
  thread_local Workspace work;

  float farthest = 0.0f;
  const int valid_count = fillRangeImage(scan, &work.im, &out, &farthest);
  if (out.invalid_points > 0)
    out.warnings.push_back(std::to_string(out.invalid_points) + " NaN, infinite or zero points skipped");
  if (valid_count == 0) {
    out.warnings.push_back("scan has no valid points");
    out.timings.total_ms = msSince(t0);
    return out;
  }
  computeSlopes(&work.im, gc.theta_thresh, gc.max_fit_residual, scan.sensor_height);
  out.timings.range_image_ms = msSince(t0);
  const double extent = imageExtent(scan, farthest);

  const auto t1 = Clock::now();
  out.env.reserve(valid_count);
  labelGroundAndCeiling(scan, gc, extent, &work, &out);
  out.timings.ground_ceiling_ms = msSince(t1);

  const auto t2 = Clock::now();
  extractContour(ws, scan.sensor_height, &work, &out);
  out.timings.contour_ms = msSince(t2);

  const auto t3 = Clock::now();
  const WallImage image = wallPolygons(ws, scan.sensor_pose.position(), extent, &work, &out);
  out.timings.polygons_ms = msSince(t3);

  const auto t4 = Clock::now();
  separateWalls(ws, options_.kdtree_membership, image, &work, &out);
  out.timings.membership_ms = msSince(t4);
  out.timings.total_ms = msSince(t0);
  return out;
}

}  // namespace trolleybot::world_model
