// The frontiers of the hybrid map (paper Sec. IV-A): frontier cells between
// known free and unknown space, clustered and split into exploration targets.

#include "world_model/hybrid_mapper_internal.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "world_model/occupancy_map.h"
#include "world_model/room_segmentation.h"

namespace trolleybot::world_model::mapper_internal {

void computeFrontiers(const WorldModelOptions& o, const std::vector<uint8_t>& near, const Vec2& base, HybridMap* map) {
  HybridMap& map_ = *map;
  map_.frontiers.clear();
  const OccupancyGrid2D& g = map_.band;
  if (g.width <= 0 || g.height <= 0) return;
  const double res = g.resolution;
  const int k = std::max(1, static_cast<int>(std::lround(o.frontiers.min_unknown_width / res)));
  const int pad = k + 1;
  // Unknown cells, the outside of the grid counted unknown — and for an
  // object search (near_only) free cells seen only from far.
  const bool near_only = o.frontiers.near_only && near.size() == g.cells.size();
  // So are obstacles (occupied in the band, not walls) seen only from far: a
  // trolley seen from afar can be too thin for a proposal, and as an
  // obstacle no frontier would lead the robot nearer to look again.
  const bool walls_known = map_.walls.cells.size() == g.cells.size();
  auto unexplored = [&](size_t i) {
    if (g.cells[i] == Cell::kUnknown) return true;
    if (!near_only || near[i]) return false;
    return g.cells[i] == Cell::kFree ||
           (g.cells[i] == Cell::kOccupied && walls_known && map_.walls.cells[i] != Cell::kOccupied);
  };
  // Only the box of the known cells matters: outside it everything is
  // unknown and joined to the outside, as the padding is (the opening, the
  // components and the growing below give the same inside the box as on the
  // whole grid). A growing map is mostly unknown margin.
  int bx0 = 0, by0 = 0, bx1 = -1, by1 = -1;
  cellBox(
      g, [](Cell c) { return c != Cell::kUnknown; }, &bx0, &by0, &bx1, &by1);
  if (bx1 < 0) return;  // nothing known
  const int bw = bx1 - bx0 + 1, bh = by1 - by0 + 1;
  std::vector<uint8_t> unseen_wall;
  if (o.frontiers.close_unseen_wall_gaps && walls_known) unseen_wall = unseenWallGaps(map_.walls, o.rooms);
  // The unknown insides of the obstacle layer's polygons (box cells).
  std::vector<uint8_t> solid;
  if (o.frontiers.obstacle_insides_known) {
    solid.assign(static_cast<size_t>(bw) * bh, 0);
    for (const MapObstacle& ob : map_.obstacle_layer) {
      const int x0 = std::max(bx0, static_cast<int>(std::floor((ob.lo.x() - g.origin.x()) / res)));
      const int y0 = std::max(by0, static_cast<int>(std::floor((ob.lo.y() - g.origin.y()) / res)));
      const int x1 = std::min(bx1, static_cast<int>(std::floor((ob.hi.x() - g.origin.x()) / res)));
      const int y1 = std::min(by1, static_cast<int>(std::floor((ob.hi.y() - g.origin.y()) / res)));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          if (g.cells[static_cast<size_t>(y) * g.width + x] == Cell::kUnknown &&
              pointInPolygon(ob.polygon, g.center(x, y)))
            solid[static_cast<size_t>(y - by0) * bw + (x - bx0)] = 1;
    }
  }
  cv::Mat unknown(bh + 2 * pad, bw + 2 * pad, CV_8U, cv::Scalar(255));
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      const bool inside_solid = !solid.empty() && solid[static_cast<size_t>(y - by0) * bw + (x - bx0)];
      unknown.at<uint8_t>(y - by0 + pad, x - bx0 + pad) =
          unexplored(i) && !inside_solid && (unseen_wall.empty() || !unseen_wall[i]) ? 255 : 0;
    }
  cv::Mat opened = unknown.clone();  // not a view: `unknown` is read below
  if (k > 1) {
    const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
    cv::morphologyEx(unknown, opened, cv::MORPH_OPEN, disc);
  }
  // Keep the unknown space that reaches the outside, and enclosed pockets
  // large enough to be part of a room (a small one is a shadow or the
  // inside of a solid thing).
  cv::Mat components, stats, centroids;
  const int nc = cv::connectedComponentsWithStats(opened, components, stats, centroids, 8, CV_32S);
  std::vector<uint8_t> open_component(nc, 0);
  const int min_pocket = static_cast<int>(std::ceil(o.frontiers.min_pocket_area / (res * res)));
  for (int i = 1; i < nc; ++i) open_component[i] = stats.at<int>(i, cv::CC_STAT_AREA) >= min_pocket;
  for (int x = 0; x < components.cols; ++x) {
    open_component[components.at<int>(0, x)] = 1;
    open_component[components.at<int>(components.rows - 1, x)] = 1;
  }
  for (int y = 0; y < components.rows; ++y) {
    open_component[components.at<int>(y, 0)] = 1;
    open_component[components.at<int>(y, components.cols - 1)] = 1;
  }
  open_component[0] = 0;  // the background (not unknown)
  // Which kept components reach the outside (the rest are pockets).
  std::vector<uint8_t> outside(nc, 0);
  for (int x = 0; x < components.cols; ++x)
    outside[components.at<int>(0, x)] = outside[components.at<int>(components.rows - 1, x)] = 1;
  for (int y = 0; y < components.rows; ++y)
    outside[components.at<int>(y, 0)] = outside[components.at<int>(y, components.cols - 1)] = 1;
  // The kept space grown back by two cells onto the unknown cells: the
  // opening also trims the staircase of a diagonal boundary, which is where
  // the free cells touch the unknown.
  cv::Mat kept(opened.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < kept.rows; ++y)
    for (int x = 0; x < kept.cols; ++x)
      if (opened.at<uint8_t>(y, x) && open_component[components.at<int>(y, x)]) kept.at<uint8_t>(y, x) = 255;
  cv::dilate(kept, kept, cv::Mat(), cv::Point(-1, -1), 2);
  auto explorable = [&](int x, int y) {  // grid coordinates
    const int ux = x - bx0 + pad, uy = y - by0 + pad;
    return kept.at<uint8_t>(uy, ux) != 0 && unknown.at<uint8_t>(uy, ux) != 0;
  };
  auto cell = [&](int x, int y) {
    return x < 0 || y < 0 || x >= g.width || y >= g.height ? Cell::kUnknown
                                                           : g.cells[static_cast<size_t>(y) * g.width + x];
  };
  // Only the free space connected to the robot (4-neighbours): a ray that
  // leaked through a gap in a wall leaves free cells outside that no robot
  // can reach, and no frontier.
  std::vector<uint8_t> reach(g.cells.size(), 0);
  {
    int rx = 0, ry = 0;
    std::vector<int> stack;
    if (g.cellOf(base, &rx, &ry) && cell(rx, ry) == Cell::kFree) {
      stack.push_back(ry * g.width + rx);
      reach[stack.back()] = 1;
    }
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int x = i % g.width, y = i / g.width;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
        const int j = ny * g.width + nx;
        if (!reach[j] && g.cells[j] == Cell::kFree) {
          reach[j] = 1;
          stack.push_back(j);
        }
      }
    }
  }
  std::vector<uint8_t> mark(g.cells.size(), 0);
  for (int y = by0; y <= by1; ++y)
    for (int x = bx0; x <= bx1; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      if (cell(x, y) != Cell::kFree || !reach[i] || unexplored(i)) continue;
      // (Most free cells border nothing explorable: that test first.)
      if (!(explorable(x - 1, y) || explorable(x + 1, y) || explorable(x, y - 1) || explorable(x, y + 1))) continue;
      bool near_occupied = false;
      for (int dy = -1; dy <= 1 && !near_occupied; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (cell(x + dx, y + dy) == Cell::kOccupied) {
            near_occupied = true;
            break;
          }
      if (!near_occupied) mark[static_cast<size_t>(y) * g.width + x] = 1;
    }
  // 8-connected clusters, in scan order (deterministic); shorter than
  // min_length end to end: dropped.
  const int min_cells = std::max(1, static_cast<int>(std::ceil(o.frontiers.min_length / res)));
  std::vector<FrontierCluster> found = clusterMarkedCells(std::move(mark), g, min_cells);
  found.erase(
      std::remove_if(found.begin(), found.end(),
                     [&](const FrontierCluster& c) { return extentOf(c.cells) + res < o.frontiers.min_length; }),
      found.end());
  const std::vector<FrontierCluster> clusters = splitFrontiers(found, o.frontiers.split_length);
  for (const FrontierCluster& c : clusters) {
    Frontier f;
    f.cells = c.cells;
    f.target = c.centroid;
    f.room = map_.roomAt(f.target);
    // The unknown it borders (within three cells): the outside, or pockets.
    int pocket_cells = 0;
    bool reaches_outside = false;
    for (const Vec2& p : c.cells) {
      const int cx = static_cast<int>(std::floor((p.x() - g.origin.x()) / res)) - bx0 + pad;
      const int cy = static_cast<int>(std::floor((p.y() - g.origin.y()) / res)) - by0 + pad;
      for (int dy = -3; dy <= 3 && !reaches_outside; ++dy)
        for (int dx = -3; dx <= 3; ++dx) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= components.cols || y >= components.rows) continue;
          const int l = components.at<int>(y, x);
          if (l <= 0 || !open_component[l]) continue;
          if (outside[l]) {
            reaches_outside = true;
            break;
          }
          pocket_cells = std::max(pocket_cells, stats.at<int>(l, cv::CC_STAT_AREA));
        }
      if (reaches_outside) break;
    }
    f.pocket_area = reaches_outside || pocket_cells == 0 ? -1.0 : pocket_cells * res * res;
    map_.frontiers.push_back(std::move(f));
  }
}

}  // namespace trolleybot::world_model::mapper_internal
