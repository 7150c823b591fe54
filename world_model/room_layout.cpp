#include "world_model/room_layout.h"

#include "world_model/options.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/errors.h"

namespace trolleybot::world_model {

bool WallLayoutOptions::isValid(std::string* why) const {
  // The option table is the one range check (world_model/options.cpp).
  return wallLayoutOptionTable().check(*this, why);
}

WallLayout::WallLayout(const WallLayoutOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("wall layout options", why);
}

void WallLayout::restore(std::vector<WallSegment> segments) {
  segments_ = std::move(segments);
  next_id_ = 1;
  for (const WallSegment& s : segments_) next_id_ = std::max(next_id_, s.id + 1);
}

int WallLayout::update(const OccupancyGrid2D& walls) {
  if (walls.width <= 0 || walls.height <= 0) return 0;
  const auto occupied = [&](size_t i) { return walls.cells[i] == Cell::kOccupied; };
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  if (!cellBox(
          walls, [](Cell c) { return c == Cell::kOccupied; }, &x0, &y0, &x1, &y1))
    return 0;
  x0 = std::max(0, x0 - 1);
  y0 = std::max(0, y0 - 1);
  x1 = std::min(walls.width - 1, x1 + 1);
  y1 = std::min(walls.height - 1, y1 + 1);
  const cv::Rect box(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  cv::Mat mask(box.height, box.width, CV_8U, cv::Scalar(0));
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      if (occupied(static_cast<size_t>(y + box.y) * walls.width + x + box.x)) mask.at<uint8_t>(y, x) = 255;
  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(mask, outlines, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  const double res = walls.resolution;
  auto toMap = [&](const cv::Point& p) -> Vec2 {
    return walls.origin + Vec2((p.x + box.x + 0.5) * res, (p.y + box.y + 0.5) * res);
  };
  int added = 0;
  for (const std::vector<cv::Point>& outline : outlines) {
    std::vector<cv::Point> poly;
    cv::approxPolyDP(outline, poly, options_.simplify_tolerance / res, true);
    const size_t n = poly.size();
    if (n < 2) continue;
    for (size_t k = 0; k < (n == 2 ? 1 : n); ++k) {
      WallSegment c;
      c.a = toMap(poly[k]);
      c.b = toMap(poly[(k + 1) % n]);
      if (c.length() < options_.min_length) continue;
      // The kept segment it runs along, if any (the nearest line).
      WallSegment* best = nullptr;
      double best_d = std::numeric_limits<double>::infinity();
      for (WallSegment& s : segments_) {
        const double len = s.length();
        if (len < 1e-9) continue;
        const Vec2 u = (s.b - s.a) / len;
        const Vec2 cu = (c.b - c.a) / c.length();
        if (std::acos(std::min(1.0, std::abs(u.dot(cu)))) > options_.association_angle) continue;
        const Vec2 normal(-u.y(), u.x());
        const double da = std::abs(normal.dot(c.a - s.a)), db = std::abs(normal.dot(c.b - s.a));
        if (std::max(da, db) > options_.association_distance) continue;
        const double t0 = std::min(u.dot(c.a - s.a), u.dot(c.b - s.a)),
                     t1 = std::max(u.dot(c.a - s.a), u.dot(c.b - s.a));
        if (t1 < -options_.association_gap || t0 > len + options_.association_gap) continue;
        if (da + db < best_d) {
          best_d = da + db;
          best = &s;
        }
      }
      if (!best) {
        c.id = next_id_++;
        segments_.push_back(c);
        ++added;
        continue;
      }
      // Stretch the kept segment over both, along the longer one's line (a
      // candidate within it changes nothing).
      const bool keep_line = best->length() >= c.length();
      if (keep_line) {
        const Vec2 u = (best->b - best->a) / best->length();
        const double ta = u.dot(c.a - best->a), tb = u.dot(c.b - best->a);
        if (std::min(ta, tb) >= -1e-3 && std::max(ta, tb) <= best->length() + 1e-3) continue;
      }
      const Vec2 o = keep_line ? best->a : c.a;
      const Vec2 u = keep_line ? (best->b - best->a).normalized() : (c.b - c.a).normalized();
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      const Vec2 ends[4] = {best->a, best->b, c.a, c.b};
      for (const Vec2& p : ends) {
        lo = std::min(lo, u.dot(p - o));
        hi = std::max(hi, u.dot(p - o));
      }
      // Keep the segment's own direction of travel (a to b).
      const bool flip = u.dot(best->b - best->a) < 0.0;
      best->a = o + u * (flip ? hi : lo);
      best->b = o + u * (flip ? lo : hi);
    }
  }
  return added;
}

std::vector<Polygon2> roomPolygons(const OccupancyGrid2D& grid, const std::vector<int32_t>& labels,
                                   const std::vector<int>& ids, double tolerance) {
  std::vector<Polygon2> out(ids.size());
  if (grid.width <= 0 || grid.height <= 0 || labels.size() != grid.cells.size()) return out;
  // Each room's box in one pass.
  int top = 0;
  for (int id : ids) top = std::max(top, id);
  std::vector<cv::Rect> boxes(static_cast<size_t>(top) + 1, cv::Rect(grid.width, grid.height, -1, -1));
  std::vector<int> x1(boxes.size(), -1), y1(boxes.size(), -1);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const int id = labels[static_cast<size_t>(y) * grid.width + x];
      if (id <= 0 || id > top) continue;
      cv::Rect& b = boxes[id];
      b.x = std::min(b.x, x);
      b.y = std::min(b.y, y);
      x1[id] = std::max(x1[id], x);
      y1[id] = std::max(y1[id], y);
    }
  const double res = grid.resolution;
  for (size_t k = 0; k < ids.size(); ++k) {
    const int id = ids[k];
    if (id <= 0 || id > top || x1[id] < 0) continue;
    const cv::Rect b(boxes[id].x, boxes[id].y, x1[id] - boxes[id].x + 1, y1[id] - boxes[id].y + 1);
    cv::Mat mask(b.height + 2, b.width + 2, CV_8U, cv::Scalar(0));
    for (int y = 0; y < b.height; ++y)
      for (int x = 0; x < b.width; ++x)
        if (labels[static_cast<size_t>(y + b.y) * grid.width + x + b.x] == id) mask.at<uint8_t>(y + 1, x + 1) = 255;
    std::vector<std::vector<cv::Point>> outlines;
    cv::findContours(mask, outlines, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    double best_area = 0.0;
    const std::vector<cv::Point>* best = nullptr;
    for (const auto& c : outlines) {
      const double a = std::abs(cv::contourArea(c));
      if (a > best_area) {
        best_area = a;
        best = &c;
      }
    }
    if (!best) continue;  // a single cell or a line of cells encloses no area
    std::vector<cv::Point> poly;
    cv::approxPolyDP(*best, poly, tolerance / res, true);
    if (poly.size() < 3) continue;
    Polygon2 p;
    for (const cv::Point& q : poly)
      p.push_back(grid.origin + Vec2((q.x - 1 + b.x + 0.5) * res, (q.y - 1 + b.y + 0.5) * res));
    if (signedArea(p) < 0.0) std::reverse(p.begin(), p.end());
    out[k] = std::move(p);
  }
  return out;
}

}  // namespace trolleybot::world_model
