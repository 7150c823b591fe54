#include "eval/layout_eval.h"

#include <algorithm>
#include <map>

#include "hw/sim/render.h"

namespace trolleybot::eval {

std::vector<int32_t> groundTruthRoomLabels(const hw::sim::World& world, const OccupancyGrid2D& grid,
                                           std::vector<bool>* corridor) {
  std::vector<int32_t> out(grid.cells.size(), 0);
  if (corridor) corridor->assign(world.rooms.size() + 1, false);
  for (size_t k = 0; k < world.rooms.size(); ++k) {
    const Polygon2& poly = world.rooms[k].polygon;
    if (corridor) (*corridor)[k + 1] = world.rooms[k].kind == hw::sim::GroundTruthRoom::Kind::kCorridor;
    if (poly.size() < 3) continue;
    Vec2 lo = poly[0], hi = poly[0];
    for (const Vec2& p : poly) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double r = grid.resolution;
    const int x0 = std::max(0, static_cast<int>((lo.x() - grid.origin.x()) / r));
    const int y0 = std::max(0, static_cast<int>((lo.y() - grid.origin.y()) / r));
    const int x1 = std::min(grid.width - 1, static_cast<int>((hi.x() - grid.origin.x()) / r));
    const int y1 = std::min(grid.height - 1, static_cast<int>((hi.y() - grid.origin.y()) / r));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        int32_t& l = out[static_cast<size_t>(y) * grid.width + x];
        if (l == 0 && pointInPolygon(poly, grid.center(x, y))) l = static_cast<int32_t>(k + 1);
      }
  }
  return out;
}

LayoutScore scoreLayout(const world_model::HybridMap& map, const hw::sim::World& world) {
  LayoutScore s;
  const OccupancyGrid2D& g = map.walls;
  if (g.cells.empty() || map.room_label.size() != g.cells.size()) return s;
  std::vector<bool> corridor;
  const std::vector<int32_t> gt = groundTruthRoomLabels(world, g, &corridor);
  std::map<std::pair<int, int>, int> overlap;
  std::map<int, int> gt_cells, map_cells;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (g.cells[i] != Cell::kFree) continue;
    const int a = gt[i], b = map.room_label[i];
    if (a > 0) ++gt_cells[a];
    if (b > 0) ++map_cells[b];
    if (a > 0 && b > 0) ++overlap[{a, b}];
  }
  int correct = 0;
  for (const auto& [room, cells] : gt_cells) {
    LayoutRoomRow row;
    row.gt = room;
    row.gt_corridor = corridor[room];
    row.gt_cells = cells;
    int best_n = 0;
    for (auto it = overlap.lower_bound({room, 0}); it != overlap.end() && it->first.first == room; ++it)
      if (it->second > best_n) {
        best_n = it->second;
        row.map_id = it->first.second;
      }
    if (row.map_id > 0) {
      row.iou = static_cast<double>(best_n) / (cells + map_cells[row.map_id] - best_n);
      if (const world_model::MapRoom* r = map.room(row.map_id)) {
        row.map_corridor = r->corridor;
        row.complete = r->complete;
      }
      correct += row.map_corridor == row.gt_corridor;
    }
    s.matched += row.iou >= 0.7;
    ++s.rooms;
    s.rows.push_back(row);
  }
  s.label_accuracy = s.rooms ? static_cast<double>(correct) / s.rooms : 0.0;
  return s;
}

void RoomIdMonitor::observe(const world_model::HybridMap& map, const hw::sim::World& world) {
  const LayoutScore s = scoreLayout(map, world);
  settled_.resize(world.rooms.size() + 1, 0);
  for (const LayoutRoomRow& r : s.rows) {
    if (r.gt <= 0 || r.gt >= static_cast<int>(settled_.size())) continue;
    int& settled = settled_[r.gt];
    if (settled != 0 && r.map_id != settled) {
      ++changes_;
      settled = 0;
    }
    if (settled == 0 && r.complete && r.iou >= 0.7) settled = r.map_id;
  }
}

void writeHybridMapPng(const world_model::HybridMap& map, const hw::sim::World& world, const std::string& title,
                       const std::string& path, const std::vector<Pose2>* trajectory, const hw::sim::BaseOptions* base,
                       const Vec2* zoom_centre, double zoom_size,
                       const std::vector<std::pair<Vec2, std::string>>* notes,
                       const std::vector<Polygon2>* truth_outlines) {
  hw::sim::WorldRenderer r(world);
  if (zoom_centre && zoom_size > 0.0) r.zoomTo(*zoom_centre, zoom_size);
  std::map<int, bool> corridor;
  for (const world_model::MapRoom& room : map.rooms) corridor[room.id] = room.corridor;
  r.drawGrid(map.band, &map.room_label, [&](int id) {
    const auto it = corridor.find(id);
    return it != corridor.end() && it->second;
  });
  for (const world_model::MapRoom& room : map.rooms)
    if (room.polygon.size() >= 3) r.drawOutline(room.polygon, {90, 90, 90}, 1, "room polygon (M_layout^room)");
  for (const world_model::WallSegment& w : map.wall_segments)
    r.drawOutline({w.a, w.b}, {210, 110, 0}, 2, "wall segment (M_layout^wall)");
  std::vector<Vec2> frontier;
  for (const world_model::Frontier& f : map.frontiers) frontier.insert(frontier.end(), f.cells.begin(), f.cells.end());
  r.drawPoints(frontier, {0, 0, 230}, 2, "frontier");
  std::vector<Vec2> targets;
  for (const world_model::Frontier& f : map.frontiers) targets.push_back(f.target);
  r.drawPoints(targets, {0, 0, 140}, 4, "frontier target");
  if (truth_outlines)
    for (const Polygon2& o : *truth_outlines) r.drawOutline(o, {0, 150, 0}, 1, "ground-truth obstacle");
  for (const world_model::MapObstacle& o : map.obstacle_layer)
    r.drawOutline(o.polygon, {160, 0, 160}, 2, "obstacle layer (fused, pruned)");
  std::map<world_model::ProposalState, std::vector<Vec2>> by_state;
  for (const auto& p : map.proposals) by_state[p.state].push_back(p.centroid);
  const std::map<world_model::ProposalState, std::array<uint8_t, 3>> colour{
      {world_model::ProposalState::kNew, {0, 160, 255}},
      {world_model::ProposalState::kInspected, {0, 220, 220}},
      {world_model::ProposalState::kTrolley, {0, 160, 0}},
      {world_model::ProposalState::kRejected, {100, 100, 100}}};
  for (const auto& [state, points] : by_state)
    r.drawPoints(points, colour.at(state), 5, std::string("proposal: ") + world_model::toString(state));
  if (trajectory) r.drawTrajectory(*trajectory);
  for (const world_model::MapRoom& room : map.rooms)
    r.drawText(room.centroid, std::to_string(room.id) + (room.complete ? "" : "?"), {20, 20, 20});
  if (base && trajectory && !trajectory->empty()) r.drawRobot(trajectory->back(), *base);
  if (notes) {
    std::vector<Vec2> at;
    for (const auto& [p, text] : *notes) at.push_back(p);
    r.drawPoints(at, {0, 90, 230}, 6, "trolley (where it stood), with its fate");
    for (const auto& [p, text] : *notes) r.drawText(p + Vec2(0.0, -0.6), text, {0, 60, 160});
  }
  r.drawTitle(title);
  r.save(path);
}

void writeHybridMapPng(const world_model::HybridMap& map, const std::string& title, const std::string& path) {
  hw::sim::World view;  // no ground truth: bounds only
  const OccupancyGrid2D& g = map.band;
  int x0 = 0, y0 = 0, x1 = g.width - 1, y1 = g.height - 1;
  cellBox(
      g, [](Cell c) { return c != Cell::kUnknown; }, &x0, &y0, &x1, &y1);
  const Vec2 margin(1.0, 1.0);
  view.bounds_min = g.origin + Vec2(x0 * g.resolution, y0 * g.resolution) - margin;
  view.bounds_max = g.origin + Vec2((x1 + 1) * g.resolution, (y1 + 1) * g.resolution) + margin;
  writeHybridMapPng(map, view, title, path);
}

}  // namespace trolleybot::eval
