#include "world_model/room_segmentation.h"

#include "world_model/options.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <queue>

#include "common/errors.h"

namespace trolleybot::world_model {

bool RoomSegmentationOptions::isValid(std::string* why) const {
  // The option table is the one range check (world_model/options.cpp).
  return roomSegmentationOptionTable().check(*this, why);
}

namespace {

/// `order` (cell indices, ascending) stably sorted by decreasing distance:
/// the exact Euclidean distance transform's values (in cells) are square
/// roots of integers, so a counting sort on the squared distance gives the
/// same order as std::stable_sort on the floats with `>`, in two passes.
void sortByDecreasingDistance(const float* D, std::vector<int>* order) {
  const size_t n = order->size();
  std::vector<uint32_t> key(n);
  uint32_t top = 0;
  for (size_t i = 0; i < n; ++i) {
    const float d = D[(*order)[i]];
    key[i] = static_cast<uint32_t>(std::lround(static_cast<double>(d) * d));
    top = std::max(top, key[i]);
  }
  std::vector<size_t> start(static_cast<size_t>(top) + 2, 0);
  for (size_t i = 0; i < n; ++i) ++start[top - key[i] + 1];  // bucket 0: the largest distance
  for (size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  std::vector<int> sorted(n);
  for (size_t i = 0; i < n; ++i) sorted[start[top - key[i]]++] = (*order)[i];
  order->swap(sorted);
}

RoomSegmentation segmentWholeGrid(const OccupancyGrid2D& grid, const RoomSegmentationOptions& o);

/// Door lines from the wall geometry (the "gap between two wall ends on one
/// line" of ROSE²-style structure identification; the rule here is ours).
/// A wall cell is a wall's *end* when the wall cells within
/// `wall_end_radius` lie on a line through it (the spread across the line's
/// principal direction at most a third of the radius) and all on one side of
/// it (none more than a cell beyond it, at least 0.6 radius on the other
/// side). Its direction is refitted on the wall up to four radii along it.
/// From each end a ray goes on along the wall's line through free space; if
/// it meets a wall at least `min_wall_gap` away that runs on along the line
/// (within 20°, up to `max_wall_gap`: the next piece of the same wall) or
/// across it (or is a corner; up to `max_corner_gap`) — not one met at a
/// slant — the gap is a door: its cells are set in `lines` (4-connected, so
/// that no 8-neighbour step crosses it). A ray that runs into unknown space
/// or off the grid closes nothing (a partial map's open edge is no door).
/// Returns the number of lines.
///
/// With `unseen` (a mask of unknown cells), the gaps of the other kind: a
/// ray may also run through unknown cells, must pass at least one, and only
/// the next piece of the same wall (met along the line) closes it — the
/// part of a wall never seen, behind furniture standing against it.
int wallGapLines(const cv::Mat& wall, const cv::Mat& space, double res, const RoomSegmentationOptions& o,
                 cv::Mat* lines, const cv::Mat* unseen = nullptr) {
  *lines = cv::Mat::zeros(wall.size(), CV_8U);
  if (o.max_wall_gap <= 0.0) return 0;
  const int w = wall.cols, h = wall.rows;
  const int R = std::max(2, static_cast<int>(std::lround(o.wall_end_radius / res)));
  std::vector<std::pair<int, int>> disk;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx)
      if (dx * dx + dy * dy <= R * R) disk.emplace_back(dx, dy);
  const double max_gap = o.max_wall_gap / res, min_gap = o.min_wall_gap / res;
  const double max_across = std::min(o.max_wall_gap, o.max_corner_gap) / res;
  int n_lines = 0;
  std::vector<std::pair<double, double>> pts;
  // The wall cells within R of (x, y) on a line through it: its direction
  // (ux, uy) and how far they reach along it either way [cells]. False for
  // a corner, a junction or a blob (spread across the line over R / 3).
  auto localLine = [&](int x, int y, double* ux, double* uy, double* lo, double* hi) {
    pts.clear();
    double mx = 0.0, my = 0.0;
    for (const auto& [dx, dy] : disk) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || !wall.at<uint8_t>(ny, nx)) continue;
      pts.emplace_back(dx, dy);
      mx += dx;
      my += dy;
    }
    if (pts.size() < 3) return false;
    mx /= pts.size();
    my /= pts.size();
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    for (const auto& [px, py] : pts) {
      sxx += (px - mx) * (px - mx);
      sxy += (px - mx) * (py - my);
      syy += (py - my) * (py - my);
    }
    const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);  // principal direction
    *ux = std::cos(angle);
    *uy = std::sin(angle);
    double across = 0.0;
    *lo = *hi = 0.0;
    for (const auto& [px, py] : pts) {
      const double along = px * *ux + py * *uy;
      *lo = std::min(*lo, along);
      *hi = std::max(*hi, along);
      across = std::max(across, std::abs(-px * *uy + py * *ux));
    }
    return across <= R / 3.0;
  };
  const double kAligned = std::cos(0.35);  // 20 degrees
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!wall.at<uint8_t>(y, x)) continue;
      // A wall end faces free space: skip cells with no free 4-neighbour.
      bool faces_free = false;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= 0 && ny >= 0 && nx < w && ny < h && space.at<uint8_t>(ny, nx)) faces_free = true;
      }
      if (!faces_free) continue;
      double ux = 0.0, uy = 0.0, lo = 0.0, hi = 0.0;
      if (!localLine(x, y, &ux, &uy, &lo, &hi)) continue;  // a corner, a junction or a blob: no straight wall
      double sx = 0.0, sy = 0.0;                           // the ray goes on beyond the end
      if (lo >= -1.0 && hi >= 0.6 * R) {
        sx = -ux;
        sy = -uy;
      } else if (hi <= 1.0 && lo <= -0.6 * R) {
        sx = ux;
        sy = uy;
      } else {
        continue;  // the wall goes on both ways: no end
      }
      // The direction from the radius is a few degrees off on a ragged
      // wall, a miss over a gap of metres: refit it on the wall cells within
      // four radii along the line (three cells of it either side), three
      // times (each fit re-centres the band on the wall).
      for (int pass = 0; pass < (o.refit_wall_direction ? 3 : 0); ++pass) {
        double rx = 0.0, ry = 0.0, rxx = 0.0, rxy = 0.0, ryy = 0.0;
        int n = 0;
        const int R4 = 4 * R;
        for (int dy = -R4; dy <= R4; ++dy)
          for (int dx = -R4; dx <= R4; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h || !wall.at<uint8_t>(ny, nx)) continue;
            const double along = -(dx * sx + dy * sy);  // >= 0 on the wall's side
            if (along < -1.0 || along > R4 || std::abs(-dx * sy + dy * sx) > 3.0) continue;
            rx += dx;
            ry += dy;
            rxx += dx * dx;
            rxy += dx * dy;
            ryy += dy * dy;
            ++n;
          }
        if (n >= 3) {
          const double cx = rx / n, cy = ry / n;
          const double a = 0.5 * std::atan2(2.0 * (rxy / n - cx * cy), (rxx / n - cx * cx) - (ryy / n - cy * cy));
          double nx = std::cos(a), ny = std::sin(a);
          if (nx * sx + ny * sy < 0.0) {
            nx = -nx;
            ny = -ny;
          }
          sx = nx;
          sy = ny;
        }
      }
      // March along the line: the first non-free cell ends the gap.
      double t = 1.0;
      int hx = -1, hy = -1;
      bool passed_unseen = false;
      for (; t <= max_gap + 1.0; t += 0.5) {
        const int cx = static_cast<int>(std::lround(x + t * sx)), cy = static_cast<int>(std::lround(y + t * sy));
        if (cx < 0 || cy < 0 || cx >= w || cy >= h) break;
        if (cx == x && cy == y) continue;
        const bool through_unseen = unseen && unseen->at<uint8_t>(cy, cx);
        passed_unseen |= through_unseen;
        if (!space.at<uint8_t>(cy, cx) && !through_unseen) {
          if (wall.at<uint8_t>(cy, cx)) {
            hx = cx;
            hy = cy;
          }
          break;
        }
        // A thin diagonal wall can pass between two steps: a wall cell
        // beside the ray (8-neighbours) ends it too, once clear of its own.
        if (t >= 2.5) {
          for (int dy = -1; dy <= 1 && hx < 0; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = cx + dx, ny = cy + dy;
              if (nx >= 0 && ny >= 0 && nx < w && ny < h && wall.at<uint8_t>(ny, nx)) {
                hx = nx;
                hy = ny;
                break;
              }
            }
          if (hx >= 0) break;
        }
      }
      if (hx < 0 || (unseen && !passed_unseen)) continue;
      const double gap = std::hypot(hx - x, hy - y) - 1.0;  // free cells between the two walls
      if (gap < min_gap || gap > max_gap) continue;
      // The wall met runs on along the line (the next piece of the same
      // wall) or across it (a door beside a corner); a wall met at a slant
      // is no door's other side. A corner or junction met counts as across.
      // A wall's end in front of another wall closes a gap up to
      // max_corner_gap; only the next piece of the same wall closes a wider
      // one (two halls' passage): a wall's end that far in front of another
      // wall is a corridor's mouth.
      double vx = 0.0, vy = 0.0, vlo = 0.0, vhi = 0.0;
      bool along = false;
      if (localLine(hx, hy, &vx, &vy, &vlo, &vhi)) {
        const double c = std::abs(vx * sx + vy * sy);
        if (c < kAligned && c > std::sqrt(1.0 - kAligned * kAligned)) continue;
        along = c >= kAligned;
      } else {
        // No line fits the cells round the wall met (a ragged end: the
        // walls layer's two faces offset, stray cells) — it still runs on
        // along the ray if there is wall within a cell of the ray's line
        // at every step of the next radius beyond it; a wall across the
        // ray (a corner, a junction) is a cell or two thick.
        int on = 0;
        for (int k = 1; k <= R; ++k) {
          const double px = hx + k * sx, py = hy + k * sy;
          bool hit = false;
          for (int d = -1; d <= 1 && !hit; ++d) {
            const int cx = static_cast<int>(std::lround(px - d * sy)), cy = static_cast<int>(std::lround(py + d * sx));
            hit = cx >= 0 && cy >= 0 && cx < w && cy < h && wall.at<uint8_t>(cy, cx);
          }
          on += hit;
        }
        along = on == R;
      }
      if (!along && (unseen || gap > max_across)) continue;
      cv::line(*lines, {x, y}, {hx, hy}, 255, 1, cv::LINE_4);
      ++n_lines;
    }
  if (unseen)
    *lines &= space | *unseen;
  else
    *lines &= space;  // only free cells are closed
  return n_lines;
}

}  // namespace

namespace {

/// `segment` applied to the box of the grid's free cells with one cell
/// around it, its labels put back on the whole grid. Outside that box
/// everything is not free and joined to the grid's border, so the furniture
/// test (islands not touching the border), the distance transform and the
/// immersion give the same result on the box as on the whole grid. A growing
/// map is mostly unknown margin: the box is what it costs.
template <typename Segment>
RoomSegmentation onFreeBox(const OccupancyGrid2D& grid, Segment segment) {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  cellBox(
      grid, [](Cell c) { return c == Cell::kFree; }, &x0, &y0, &x1, &y1);
  if (x1 < 0 || (x0 <= 1 && y0 <= 1 && x1 >= grid.width - 2 && y1 >= grid.height - 2)) return segment(grid);
  x0 = std::max(0, x0 - 1);
  y0 = std::max(0, y0 - 1);
  x1 = std::min(grid.width - 1, x1 + 1);
  y1 = std::min(grid.height - 1, y1 + 1);
  OccupancyGrid2D box;
  box.resolution = grid.resolution;
  box.origin = grid.origin + Vec2(x0 * grid.resolution, y0 * grid.resolution);
  box.width = x1 - x0 + 1;
  box.height = y1 - y0 + 1;
  box.cells.resize(static_cast<size_t>(box.width) * box.height);
  for (int y = 0; y < box.height; ++y)
    std::copy_n(grid.cells.begin() + static_cast<std::ptrdiff_t>(y + y0) * grid.width + x0, box.width,
                box.cells.begin() + static_cast<std::ptrdiff_t>(y) * box.width);
  RoomSegmentation inner = segment(box);
  RoomSegmentation out = inner;
  out.width = grid.width;
  out.height = grid.height;
  out.label.assign(static_cast<size_t>(grid.width) * grid.height, 0);
  for (int y = 0; y < box.height; ++y)
    std::copy_n(inner.label.begin() + static_cast<std::ptrdiff_t>(y) * box.width, box.width,
                out.label.begin() + static_cast<std::ptrdiff_t>(y + y0) * grid.width + x0);
  return out;
}

RoomSegmentation segmentAtCoarserCells(const OccupancyGrid2D& grid, int factor, const RoomSegmentationOptions& o);

}  // namespace

bool furnitureSized(int64_t area, int box_w, int box_h, bool touches_border, double resolution,
                    const RoomSegmentationOptions& o) {
  return !touches_border && static_cast<double>(area) * (resolution * resolution) <= o.max_furniture_area &&
         std::max(box_w, box_h) * resolution <= o.max_furniture_extent;
}

bool wallPieceShaped(int64_t area, int box_w, int box_h, double resolution, const RoomSegmentationOptions& o) {
  if (o.wall_piece_min_length <= 0.0) return false;
  const double length = std::hypot(box_w, box_h) * resolution;
  return length >= o.wall_piece_min_length &&
         static_cast<double>(area) * resolution * resolution <= o.wall_piece_max_thickness * length;
}

std::vector<int> roomNeighbourCounts(const int32_t* label, int width, int x0, int y0, int x1, int y1, int max_id,
                                     double min_border_cells) {
  // 8-neighbour pairs per (smaller id, larger id): a straight border gives
  // three per cell of its length.
  std::map<std::pair<int, int>, int> pairs;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const int a = label[static_cast<size_t>(y) * width + x];
      if (a <= 0) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}, std::pair{1, 1}, std::pair{-1, 1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < x0 || nx > x1 || ny > y1) continue;
        const int b = label[static_cast<size_t>(ny) * width + nx];
        if (b > 0 && b != a) ++pairs[{std::min(a, b), std::max(a, b)}];
      }
    }
  std::vector<int> count(static_cast<size_t>(std::max(0, max_id)) + 1, 0);
  for (const auto& [ab, n] : pairs)
    if (n >= 3.0 * min_border_cells && ab.second <= max_id) {
      ++count[ab.first];
      ++count[ab.second];
    }
  return count;
}

std::vector<uint8_t> unseenWallGaps(const OccupancyGrid2D& grid, const RoomSegmentationOptions& o) {
  std::vector<uint8_t> out(grid.cells.size(), 0);
  if (grid.width <= 0 || grid.height <= 0 || o.max_wall_gap <= 0.0) return out;
  cv::Mat wall(grid.height, grid.width, CV_8U), space(grid.height, grid.width, CV_8U),
      unseen(grid.height, grid.width, CV_8U), lines;
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const Cell c = grid.cells[static_cast<size_t>(y) * grid.width + x];
      wall.at<uint8_t>(y, x) = c == Cell::kOccupied ? 255 : 0;
      space.at<uint8_t>(y, x) = c == Cell::kFree ? 255 : 0;
      unseen.at<uint8_t>(y, x) = c == Cell::kUnknown ? 255 : 0;
    }
  wallGapLines(wall, space, grid.resolution, o, &lines, &unseen);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      if (lines.at<uint8_t>(y, x)) out[static_cast<size_t>(y) * grid.width + x] = 1;
  return out;
}

RoomSegmentation segmentRooms(const OccupancyGrid2D& grid, const RoomSegmentationOptions& o) {
  std::string why;
  if (!o.isValid(&why)) throw InputError("room segmentation options", why);
  return onFreeBox(grid, [&](const OccupancyGrid2D& g) { return segmentWholeGrid(g, o); });
}

RoomSegmentation segmentRoomsCoarse(const OccupancyGrid2D& grid, int factor, const RoomSegmentationOptions& o) {
  if (factor <= 1) return segmentRooms(grid, o);
  std::string why;
  if (!o.isValid(&why)) throw InputError("room segmentation options", why);
  return onFreeBox(grid, [&](const OccupancyGrid2D& g) { return segmentAtCoarserCells(g, factor, o); });
}

namespace {

RoomSegmentation segmentAtCoarserCells(const OccupancyGrid2D& grid, int factor, const RoomSegmentationOptions& o) {
  OccupancyGrid2D coarse;
  coarse.origin = grid.origin;
  coarse.resolution = grid.resolution * factor;
  coarse.width = (grid.width + factor - 1) / factor;
  coarse.height = (grid.height + factor - 1) / factor;
  coarse.cells.assign(static_cast<size_t>(coarse.width) * coarse.height, Cell::kFree);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const Cell c = grid.cells[static_cast<size_t>(y) * grid.width + x];
      Cell& k = coarse.cells[static_cast<size_t>(y / factor) * coarse.width + x / factor];
      if (c == Cell::kOccupied)
        k = Cell::kOccupied;
      else if (c == Cell::kUnknown && k == Cell::kFree)
        k = Cell::kUnknown;
    }
  // Coarse cells hanging over the grid's edge: their missing cells are not free.
  for (int y = 0; y < coarse.height; ++y)
    for (int x = 0; x < coarse.width; ++x)
      if ((x + 1) * factor > grid.width || (y + 1) * factor > grid.height) {
        Cell& k = coarse.cells[static_cast<size_t>(y) * coarse.width + x];
        if (k == Cell::kFree) k = Cell::kUnknown;
      }
  const RoomSegmentation cs = segmentWholeGrid(coarse, o);
  RoomSegmentation out = cs;
  out.width = grid.width;
  out.height = grid.height;
  out.label.assign(static_cast<size_t>(grid.width) * grid.height, 0);
  std::vector<int> queue;
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x) {
      const size_t i = static_cast<size_t>(y) * grid.width + x;
      if (grid.cells[i] != Cell::kFree) continue;
      const int l = cs.label[static_cast<size_t>(y / factor) * coarse.width + x / factor];
      if (l > 0) {
        out.label[i] = l;
        queue.push_back(static_cast<int>(i));
      }
    }
  for (size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head], x = i % grid.width, y = i / grid.width;
    for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= grid.width || ny >= grid.height) continue;
      const size_t j = static_cast<size_t>(ny) * grid.width + nx;
      if (out.label[j] != 0 || grid.cells[j] != Cell::kFree) continue;
      out.label[j] = out.label[i];
      queue.push_back(static_cast<int>(j));
    }
  }
  return out;
}

RoomSegmentation segmentWholeGrid(const OccupancyGrid2D& grid, const RoomSegmentationOptions& o) {
  RoomSegmentation out;
  out.width = grid.width;
  out.height = grid.height;
  out.label.assign(static_cast<size_t>(grid.width) * grid.height, 0);
  if (grid.width == 0 || grid.height == 0) return out;
  const double res = grid.resolution;
  const double cell_area = res * res;
  cv::Mat free(grid.height, grid.width, CV_8U);
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      free.at<uint8_t>(y, x) = grid.cells[static_cast<size_t>(y) * grid.width + x] == Cell::kFree ? 255 : 0;
  if (cv::countNonZero(free) == 0) return out;

  // 1. Furniture islands become free for the partition; pieces of wall
  //    (long and thin, seen: nine tenths of their cells occupied — a
  //    LiDAR shadow is long and thin too) stay.
  cv::Mat blocked = 255 - free, islands, stats, centroids;
  const int n_blocked = cv::connectedComponentsWithStats(blocked, islands, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> furniture(n_blocked, 0);
  std::vector<int64_t> occupied(n_blocked, 0);
  for (int y = 0; y < grid.height; ++y) {
    const int* row = islands.ptr<int>(y);
    for (int x = 0; x < grid.width; ++x)
      if (row[x] > 0 && grid.cells[static_cast<size_t>(y) * grid.width + x] == Cell::kOccupied) ++occupied[row[x]];
  }
  for (int i = 1; i < n_blocked; ++i) {
    const int bx = stats.at<int>(i, cv::CC_STAT_LEFT), by = stats.at<int>(i, cv::CC_STAT_TOP);
    const int bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool border = bx == 0 || by == 0 || bx + bw == grid.width || by + bh == grid.height;
    const int64_t cells = stats.at<int>(i, cv::CC_STAT_AREA);
    const bool wall_piece = 10 * occupied[i] >= 9 * cells && wallPieceShaped(cells, bw, bh, res, o);
    if (furnitureSized(cells, bw, bh, border, res, o) && !wall_piece) {
      furniture[i] = 1;
      ++out.furniture_islands;
    }
  }
  cv::Mat space = free.clone();
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      if (furniture[islands.at<int>(y, x)]) space.at<uint8_t>(y, x) = 255;
  // 1b. Doors from the wall geometry: gaps along a wall's line are closed.
  cv::Mat wall_cells(grid.height, grid.width, CV_8U), gap_lines;
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      wall_cells.at<uint8_t>(y, x) =
          grid.cells[static_cast<size_t>(y) * grid.width + x] == Cell::kOccupied && !space.at<uint8_t>(y, x) ? 255 : 0;
  out.wall_gaps = wallGapLines(wall_cells, space, grid.resolution, o, &gap_lines);
  if (out.wall_gaps > 0) space &= ~gap_lines;
  if (cv::countNonZero(space) == grid.width * grid.height) {
    // Nothing to measure a distance to (a free grid, or only furniture in
    // it): one room.
    for (int y = 0; y < grid.height; ++y)
      for (int x = 0; x < grid.width; ++x)
        if (free.at<uint8_t>(y, x)) out.label[static_cast<size_t>(y) * grid.width + x] = 1;
    out.rooms = 1;
    out.corridor.assign(2, false);
    out.neighbours.assign(2, 0);
    return out;
  }

  // 2.-3. Immersion with persistence: free cells in order of decreasing
  //    distance to an obstacle; a cell next to no region starts one (a
  //    peak), a cell next to one joins it, a cell where regions meet joins
  //    the one with the highest peak and the others merge into it unless
  //    the meeting is a door: at a level d no more than max_door_width / 2
  //    and below door_ratio times the lower of the two peaks (a narrowing
  //    much narrower than the smaller room). Regions smaller than
  //    min_core_area when they meet always merge (noise in the distance).
  cv::Mat dist;
  cv::distanceTransform(space, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const int w = grid.width, h = grid.height;
  std::vector<int> order;
  order.reserve(static_cast<size_t>(cv::countNonZero(space)));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (space.at<uint8_t>(y, x)) order.push_back(y * w + x);
  sortByDecreasingDistance(dist.ptr<float>(0), &order);  // in cells: square roots of integers
  dist *= res;                                           // metres
  const float* D = dist.ptr<float>(0);
  std::vector<int> region(static_cast<size_t>(w) * h, -1);
  std::vector<int> parent;
  std::vector<float> peak;
  std::vector<int64_t> area;
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  const int64_t min_core_cells = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(o.min_core_area / cell_area)));
  for (int i : order) {
    const int x = i % w, y = i / w;
    const float d = D[i];
    int roots[8], n = 0;
    int last = -1;  // neighbours mostly share their part: its root is found once
    const bool inside = x > 0 && y > 0 && x < w - 1 && y < h - 1;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((!dx && !dy) || (!inside && (nx < 0 || ny < 0 || nx >= w || ny >= h))) continue;
        const int r0 = region[static_cast<size_t>(ny) * w + nx];
        if (r0 < 0 || r0 == last) continue;
        last = r0;
        const int r = find(r0);
        if (std::find(roots, roots + n, r) == roots + n) roots[n++] = r;
      }
    if (n == 0) {
      region[i] = static_cast<int>(parent.size());
      parent.push_back(region[i]);
      peak.push_back(d);
      area.push_back(1);
      continue;
    }
    int c = roots[0];
    for (int k = 1; k < n; ++k)
      if (peak[roots[k]] > peak[c]) c = roots[k];
    for (int k = 0; k < n; ++k) {
      const int r = roots[k];
      if (r == c) continue;
      const bool door = d <= o.max_door_width / 2 && d < o.door_ratio * std::min(peak[r], peak[c]) &&
                        area[r] >= min_core_cells && area[c] >= min_core_cells;
      if (!door) {
        parent[r] = c;
        area[c] += area[r];
      }
    }
    region[i] = c;
    ++area[c];
  }
  // Regions, numbered 1..n, as the markers of the clean-up.
  // A region is numbered where its first cell comes in the immersion's
  // order: the cell that started its oldest part (parts are numbered as
  // they start), so the parts in index order give the same numbers as the
  // cells in that order, and the cells are then marked in row order.
  cv::Mat markers = cv::Mat::zeros(h, w, CV_32S);
  int best_count = 0;
  {
    std::vector<int> number(parent.size(), 0), root_number(parent.size(), 0);
    for (size_t k = 0; k < parent.size(); ++k) {
      const int r = find(static_cast<int>(k));
      if (!root_number[r]) root_number[r] = ++best_count;
      number[k] = root_number[r];
    }
    int* M = markers.ptr<int>(0);
    for (size_t i = 0; i < region.size(); ++i)
      if (region[i] >= 0) M[i] = number[region[i]];
  }
  if (out.wall_gaps > 0) {
    // The door lines' cells take the region reached first (4-neighbours,
    // breadth first from the marked cells in row order).
    // Only marked cells beside an unmarked line cell can spread: they alone
    // are queued, in the same row order.
    std::vector<int> queue;
    const int* M0 = markers.ptr<int>(0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int i = y * w + x;
        if (M0[i] <= 0) continue;
        auto open = [&](int nx, int ny) {
          return nx >= 0 && ny >= 0 && nx < w && ny < h && M0[ny * w + nx] == 0 && gap_lines.at<uint8_t>(ny, nx);
        };
        if (open(x + 1, y) || open(x - 1, y) || open(x, y + 1) || open(x, y - 1)) queue.push_back(i);
      }
    for (size_t head = 0; head < queue.size(); ++head) {
      const int i = queue[head], x = i % w, y = i / w;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        if (markers.at<int>(ny, nx) != 0 || !gap_lines.at<uint8_t>(ny, nx)) continue;
        markers.at<int>(ny, nx) = markers.at<int>(y, x);
        queue.push_back(ny * w + nx);
      }
    }
  }
  // 4. Clean-up: segments too small for a room join a neighbour (union-find).
  std::vector<int> merge_to(best_count + 1);
  for (int i = 0; i <= best_count; ++i) merge_to[i] = i;
  auto root = [&](int a) {
    while (merge_to[a] != a) a = merge_to[a] = merge_to[merge_to[a]];
    return a;
  };
  const int* M = markers.ptr<int>(0);
  std::vector<int> rt(best_count + 1, 0);  // root() of every marker, 0 for none
  auto roots = [&] {
    for (int a = 1; a <= best_count; ++a) rt[a] = root(a);
  };
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> room_area(best_count + 1, 0.0);
    std::map<std::pair<int, int>, int> border;  // 4-neighbour cell pairs between two rooms
    roots();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int a = rt[M[y * w + x]];
        if (!a) continue;
        room_area[a] += cell_area;
        if (x + 1 < w) {
          const int b = rt[M[y * w + x + 1]];
          if (b && b != a) ++border[{std::min(a, b), std::max(a, b)}];
        }
        if (y + 1 < h) {
          const int b = rt[M[(y + 1) * w + x]];
          if (b && b != a) ++border[{std::min(a, b), std::max(a, b)}];
        }
      }
    bool merged = false;
    // Small segments: into the neighbour with the longest border.
    for (int a = 1; a <= best_count; ++a) {
      if (root(a) != a || room_area[a] >= o.min_room_area || room_area[a] == 0.0) continue;
      int best = 0, best_cells = 0;
      for (const auto& [ab, cells] : border) {
        const int other = ab.first == a ? ab.second : ab.second == a ? ab.first : 0;
        if (other && root(other) != a && cells > best_cells) {
          best_cells = cells;
          best = root(other);
        }
      }
      if (best) {
        merge_to[a] = best;
        merged = true;
      }
    }
    if (!merged) break;
  }
  // Renumber 1..rooms; only the originally free cells are labelled.
  std::vector<int> room_number(best_count + 1, 0);
  roots();
  const uint8_t* F = free.ptr<uint8_t>(0);
  for (int i = 0; i < w * h; ++i) {
    const int r = rt[M[i]];
    if (!r || !F[i]) continue;
    if (!room_number[r]) room_number[r] = ++out.rooms;
    out.label[i] = room_number[r];
  }
  std::vector<int> room_of(best_count + 1, 0);  // per marker
  for (int a = 1; a <= best_count; ++a) room_of[a] = room_number[rt[a]];
  // Labels, the paper's rule (Sec. III-B): a room adjacent to more than
  // three others is a corridor. Adjacent: sharing a border of at least
  // min_shared_border (8-neighbours across free cells of the partition).
  std::vector<int32_t> rooms_of(static_cast<size_t>(w) * h);
  for (int i = 0; i < w * h; ++i) rooms_of[i] = room_of[M[i]];
  out.neighbours = roomNeighbourCounts(rooms_of.data(), w, 0, 0, w - 1, h - 1, out.rooms, o.min_shared_border / res);
  out.corridor.assign(out.rooms + 1, false);
  for (int k = 1; k <= out.rooms; ++k) out.corridor[k] = out.neighbours[k] > o.corridor_min_neighbours;
  return out;
}

}  // namespace
}  // namespace trolleybot::world_model
