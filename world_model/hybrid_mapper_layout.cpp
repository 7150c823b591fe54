// The room layout's update (paper Sec. III-B on the mapper's grids): rooms
// with their ids kept and the complete ones frozen, room polygons, wall
// segments, then the frontiers; run on the mapper's thread or its worker.

#include "world_model/hybrid_mapper_internal.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "world_model/occupancy_map.h"
#include "world_model/room_segmentation.h"

namespace trolleybot::world_model::mapper_internal {

/// Moves `labels`, on the grid at `origin` of `width` x `height` cells,
/// onto the grid of `g` (grown: same resolution, cells aligned).
void moveLabels(const OccupancyGrid2D& g, std::vector<int32_t>* labels, Vec2* origin, int* width, int* height) {
  if (*width == g.width && *height == g.height && (*origin - g.origin).norm() <= 1e-9) return;
  std::vector<int32_t> moved(static_cast<size_t>(g.width) * g.height, 0);
  const double res = g.resolution;
  const int dx = static_cast<int>(std::lround((origin->x() - g.origin.x()) / res));
  const int dy = static_cast<int>(std::lround((origin->y() - g.origin.y()) / res));
  for (int y = 0; y < *height; ++y)
    for (int x = 0; x < *width; ++x) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
      moved[static_cast<size_t>(ny) * g.width + nx] = (*labels)[static_cast<size_t>(y) * *width + x];
    }
  labels->swap(moved);
  *origin = g.origin;
  *width = g.width;
  *height = g.height;
}

namespace {

/// Per room id (labels `label` on the grid `g`, ids below `ids`): its cells
/// with a 4-neighbour in an unknown piece larger than furniture (a
/// connected unknown region over `rooms_.max_furniture_area` or
/// `max_furniture_extent`, or touching the box [bx0, bx1] x [by0, by1]).
std::vector<int> unknownEdgeCells(const OccupancyGrid2D& g, const std::vector<int32_t>& label, int bx0, int by0,
                                  int bx1, int by1, size_t ids, const RoomSegmentationOptions& rooms) {
  std::vector<int> edge(ids, 0);
  if (bx1 < bx0 || by1 < by0) return edge;
  const int bw = bx1 - bx0 + 1, bh = by1 - by0 + 1;
  cv::Mat unknown(bh, bw, CV_8U);
  for (int y = 0; y < bh; ++y)
    for (int x = 0; x < bw; ++x)
      unknown.at<uint8_t>(y, x) = g.cells[static_cast<size_t>(y + by0) * g.width + x + bx0] == Cell::kUnknown ? 255 : 0;
  cv::Mat comp, stats, centroids;
  const int n = cv::connectedComponentsWithStats(unknown, comp, stats, centroids, 4, CV_32S);
  std::vector<uint8_t> large(n, 0);
  const double res = g.resolution;
  for (int k = 1; k < n; ++k) {
    const int x = stats.at<int>(k, cv::CC_STAT_LEFT), y = stats.at<int>(k, cv::CC_STAT_TOP);
    const int w = stats.at<int>(k, cv::CC_STAT_WIDTH), h = stats.at<int>(k, cv::CC_STAT_HEIGHT);
    const bool border = x == 0 || y == 0 || x + w == bw || y + h == bh;
    large[k] = !furnitureSized(stats.at<int>(k, cv::CC_STAT_AREA), w, h, border, res, rooms);
  }
  for (int y = 0; y < bh; ++y)
    for (int x = 0; x < bw; ++x) {
      const int id = label[static_cast<size_t>(y + by0) * g.width + x + bx0];
      if (id <= 0 || static_cast<size_t>(id) >= ids) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        const bool outside = nx < 0 || ny < 0 || nx >= bw || ny >= bh;
        if (outside || large[comp.at<int>(ny, nx)]) {  // beyond the box: unknown
          ++edge[id];
          break;
        }
      }
    }
  return edge;
}

}  // namespace

/// One layout update (paper Sec. III-B) on the grids and obstacle layer of
/// `map`: its room labels, rooms (ids from `mem`, frozen rooms kept), wall
/// segments and frontiers, `mem` updated. Reads nothing else: it may run on
/// another thread.
void runLayout(const WorldModelOptions& o, const std::vector<uint8_t>& near, const Vec2& base, LayoutMemory* mem,
               HybridMap* map, double* layout_ms, double* frontiers_ms) {
  const auto t0 = std::chrono::steady_clock::now();
  LayoutMemory& m = *mem;
  HybridMap& map_ = *map;
  const OccupancyGrid2D& g = map_.walls;
  const size_t n = g.cells.size();
  // Labels exist only on free cells, inside the box of the known ones: the
  // passes below run over that box (in row order, as over the whole grid).
  int bx0 = 0, by0 = 0, bx1 = -1, by1 = -1;
  cellBox(
      g, [](Cell c) { return c != Cell::kUnknown; }, &bx0, &by0, &bx1, &by1);
  auto forBox = [&](auto&& f) {
    for (int y = by0; y <= by1; ++y) {
      const size_t row = static_cast<size_t>(y) * g.width;
      for (size_t i = row + bx0; i <= row + static_cast<size_t>(bx1); ++i) f(i);
    }
  };
  const RoomSegmentation seg = segmentRoomsCoarse(g, o.mapper.layout_coarsening, o.rooms);
  // Per-id tables (ids below next_room_id, segments 1..seg.rooms) instead of
  // maps: this runs over every cell of the grid.
  const size_t ids = static_cast<size_t>(m.next_room_id) + static_cast<size_t>(seg.rooms) + 1;
  std::vector<uint8_t> frozen(ids, 0);
  for (int id : m.frozen)
    if (id > 0 && static_cast<size_t>(id) < ids) frozen[id] = 1;
  auto is_frozen = [&](int id) { return id > 0 && static_cast<size_t>(id) < ids && frozen[id]; };
  std::vector<int32_t> out(n, 0);
  // Frozen rooms keep their cells.
  forBox([&](size_t i) {
    if (is_frozen(m.labels[i])) out[i] = m.labels[i];
  });
  // Overlaps of the new segments' unfrozen cells with the old rooms.
  std::vector<int> seg_cells(seg.rooms + 1, 0);
  std::map<std::pair<int, int>, int> overlap;  // (segment, old id) -> cells, from the runs below
  std::vector<int> old_cells(ids, 0);
  {
    // Runs of equal (segment, old) pairs along rows are counted at once.
    int run_s = 0, run_old = 0, run = 0;
    auto flush = [&] {
      if (run > 0 && run_s > 0 && run_old != 0) overlap[{run_s, run_old}] += run;
      run = 0;
    };
    forBox([&](size_t i) {
      const int s = seg.label[i], old = m.labels[i];
      if (old > 0 && static_cast<size_t>(old) < ids) ++old_cells[old];
      int key_old = 0;
      if (s > 0) {
        if (out[i] > 0) {
          key_old = -out[i];  // negative: a frozen room
        } else {
          ++seg_cells[s];
          key_old = old > 0 ? old : 0;
        }
      }
      if (s != run_s || key_old != run_old) {
        flush();
        run_s = s;
        run_old = key_old;
      }
      ++run;
    });
    flush();
  }
  const int min_cells = static_cast<int>(std::ceil(o.rooms.min_room_area / (g.resolution * g.resolution)));
  std::vector<int> id_of(seg.rooms + 1, 0);
  struct Match {
    int count, segment, old;
  };
  std::vector<Match> matches;
  for (const auto& [key, count] : overlap)
    if (key.second > 0 && !is_frozen(key.second)) matches.push_back({count, key.first, key.second});
  std::sort(matches.begin(), matches.end(), [](const Match& a, const Match& b) {
    return a.count != b.count ? a.count > b.count : std::tie(a.segment, a.old) < std::tie(b.segment, b.old);
  });
  std::vector<uint8_t> used(ids, 0);
  for (const Match& mt : matches) {
    if (id_of[mt.segment] != 0 || used[mt.old]) continue;
    if (3 * mt.count < std::min(seg_cells[mt.segment], old_cells[mt.old])) continue;
    id_of[mt.segment] = mt.old;
    used[mt.old] = 1;
  }
  for (int s = 1; s <= seg.rooms; ++s)
    if (id_of[s] == 0 && seg_cells[s] >= min_cells) id_of[s] = m.next_room_id++;
  forBox([&](size_t i) {
    if (out[i] == 0 && seg.label[i] > 0) out[i] = id_of[seg.label[i]];
  });
  // Too small to be a room (free cells in a wall's gaps, behind furniture,
  // cut off from every room): dropped.
  const size_t top = static_cast<size_t>(m.next_room_id) + 1;
  std::vector<int> cells_of(std::max(top, ids), 0);
  forBox([&](size_t i) {
    if (out[i] > 0) ++cells_of[out[i]];
  });
  forBox([&](size_t i) {
    if (out[i] > 0 && cells_of[out[i]] < min_cells && !is_frozen(out[i])) out[i] = 0;
  });
  // The segmented cells left without a room that touch an unfrozen room
  // join it (4-neighbours, breadth first from the rooms' cells in row
  // order): what is left of a segment that is mostly a frozen room — the
  // cells of its door line, the corridor's when the room froze and the
  // room's segment's now — was dropped and left a gap between the frozen
  // room and its neighbours (no shared border: a corridor counted as a
  // room).
  {
    auto open = [&](int x, int y) {
      if (x < bx0 || y < by0 || x > bx1 || y > by1) return false;
      const size_t j = static_cast<size_t>(y) * g.width + x;
      return out[j] == 0 && seg.label[j] > 0;
    };
    std::vector<size_t> queue;
    forBox([&](size_t i) {
      if (out[i] <= 0 || is_frozen(out[i])) return;
      const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
      if (open(x + 1, y) || open(x - 1, y) || open(x, y + 1) || open(x, y - 1)) queue.push_back(i);
    });
    for (size_t head = 0; head < queue.size(); ++head) {
      const size_t i = queue[head];
      const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        if (!open(x + dx, y + dy)) continue;
        const size_t j = static_cast<size_t>(y + dy) * g.width + (x + dx);
        out[j] = out[i];
        ++cells_of[out[j]];
        queue.push_back(j);
      }
    }
  }
  m.labels = out;
  map_.room_label = out;

  // Rooms: cells, centroids, neighbours (a shared border of at least
  // rooms.min_shared_border), the paper's label.
  std::vector<MapRoom> rooms(cells_of.size());
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const int a = out[static_cast<size_t>(y) * g.width + x];
      if (a <= 0) continue;
      MapRoom& r = rooms[a];
      r.id = a;
      ++r.cells;
      r.centroid += g.center(x, y);
    }
  // Two frozen rooms keep the cells they froze with: a door's line may be
  // in neither. The border is counted across up to two free cells without a
  // room (each side's cells grown into them, breadth first, two steps).
  std::vector<int32_t> bridged = out;
  {
    // Only the rooms' cells beside a free cell without a room can grow.
    auto growsInto = [&](int x, int y) {
      if (x < bx0 || y < by0 || x > bx1 || y > by1) return false;
      const size_t j = static_cast<size_t>(y) * g.width + x;
      return bridged[j] == 0 && g.cells[j] == Cell::kFree;
    };
    std::vector<size_t> front, next;
    forBox([&](size_t i) {
      if (bridged[i] <= 0) return;
      const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
      if (growsInto(x + 1, y) || growsInto(x - 1, y) || growsInto(x, y + 1) || growsInto(x, y - 1)) front.push_back(i);
    });
    for (int step = 0; step < 2 && !front.empty(); ++step) {
      next.clear();
      for (size_t i : front) {
        const int x = static_cast<int>(i % g.width), y = static_cast<int>(i / g.width);
        for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
          const int nx = x + dx, ny = y + dy;
          if (!growsInto(nx, ny)) continue;
          const size_t j = static_cast<size_t>(ny) * g.width + nx;
          bridged[j] = bridged[i];
          next.push_back(j);
        }
      }
      front.swap(next);
    }
  }
  const std::vector<int> neighbours =
      bx1 >= bx0 ? roomNeighbourCounts(bridged.data(), g.width, bx0, by0, bx1, by1, static_cast<int>(rooms.size()) - 1,
                                       o.rooms.min_shared_border / g.resolution)
                 : std::vector<int>(rooms.size(), 0);
  map_.rooms.clear();
  for (size_t id = 1; id < rooms.size(); ++id) {
    MapRoom& r = rooms[id];
    if (r.cells == 0) continue;
    r.centroid /= static_cast<double>(r.cells);
    r.neighbours = neighbours[id];
    r.corridor = r.neighbours > o.rooms.corridor_min_neighbours;
    map_.rooms.push_back(r);
  }
  // The layout's geometry: room polygons from the cells, wall segments from
  // the walls layer.
  std::vector<int> room_ids;
  for (const MapRoom& r : map_.rooms) room_ids.push_back(r.id);
  std::vector<Polygon2> outlines = roomPolygons(g, out, room_ids, g.resolution);
  for (size_t k = 0; k < map_.rooms.size(); ++k) map_.rooms[k].polygon = std::move(outlines[k]);
  m.wall_layout.update(g);
  map_.wall_segments = m.wall_layout.segments();
  *layout_ms = msSince(t0);

  const auto t1 = std::chrono::steady_clock::now();
  computeFrontiers(o, near, base, map);
  *frontiers_ms = msSince(t1);

  // Completeness: no frontier in the room, a stable area and fully seen —
  // few of its cells border unknown space larger than furniture (a long
  // shadow across a room, the unseen rest of the building).
  std::set<int> with_frontier;
  for (const Frontier& f : map_.frontiers)
    for (const Vec2& c : f.cells) with_frontier.insert(map_.roomAt(c));
  std::vector<int> unknown_edge;  // counted only once some room may freeze
  for (MapRoom& r : map_.rooms) {
    const auto prev = m.previous_cells.find(r.id);
    if (!m.frozen.count(r.id) && prev != m.previous_cells.end() && !with_frontier.count(r.id) &&
        std::abs(r.cells - prev->second) <= o.mapper.complete_area_change * r.cells &&
        r.cells * g.resolution * g.resolution >= o.mapper.complete_min_area) {
      if (unknown_edge.empty()) unknown_edge = unknownEdgeCells(g, out, bx0, by0, bx1, by1, cells_of.size(), o.rooms);
      const int edge = static_cast<size_t>(r.id) < unknown_edge.size() ? unknown_edge[r.id] : 0;
      if (edge <= o.mapper.complete_unknown_edge * r.cells) m.frozen.insert(r.id);
    }
    r.complete = m.frozen.count(r.id) > 0;
  }
  m.previous_cells.clear();
  for (const MapRoom& r : map_.rooms) m.previous_cells[r.id] = r.cells;
}

}  // namespace trolleybot::world_model::mapper_internal
