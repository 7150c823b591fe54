#pragma once
/// The hybrid map's room layout scored against a world's ground-truth rooms
/// (issue #12 §4, `trolleybot eval layout WORLD --sweep`): each GT room is
/// matched to the map room that covers most of it (IoU over the map's free
/// cells, so that walls and unseen space count for neither), matched when
/// IoU >= 0.7, and its room/corridor label checked; over a sweep,
/// RoomIdMonitor counts how often a GT room whose match is complete
/// (frozen) changes its id. Also the pictures of a hybrid map.

#include <string>
#include <vector>

#include "hw/sim/simulator.h"
#include "hw/sim/world.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::eval {

/// Per cell of `grid`: the 1-based index of the GT room whose polygon holds
/// the cell's centre, 0 for none; `corridor[k]` says whether room k is one.
std::vector<int32_t> groundTruthRoomLabels(const hw::sim::World& world, const OccupancyGrid2D& grid,
                                           std::vector<bool>* corridor = nullptr);

struct LayoutRoomRow {
  int gt = 0;  ///< 1-based GT room
  bool gt_corridor = false;
  int gt_cells = 0;  ///< its free cells in the map
  int map_id = 0;    ///< best map room (0: none)
  double iou = 0.0;
  bool map_corridor = false;
  bool complete = false;
};

struct LayoutScore {
  int matched = 0, rooms = 0;   ///< GT rooms with IoU >= 0.7, GT rooms with free cells in the map
  double label_accuracy = 0.0;  ///< over those GT rooms (their best map room's label)
  std::vector<LayoutRoomRow> rows;
};

LayoutScore scoreLayout(const world_model::HybridMap& map, const hw::sim::World& world);

/// Counts id changes of fully seen rooms over a sweep: once a GT room's best
/// map room is complete, a later best match with another id is a change.
class RoomIdMonitor {
 public:
  void observe(const world_model::HybridMap& map, const hw::sim::World& world);
  int changes() const { return changes_; }

 private:
  std::vector<int> settled_;  ///< per GT room: the id of its complete match (0: none yet)
  int changes_ = 0;
};

/// The hybrid map as a picture: band occupancy with rooms tinted by id and
/// label (their ids written at their centroids), frontiers, proposals by
/// state, this scan's obstacle footprints, an optional trajectory and robot.
void writeHybridMapPng(const world_model::HybridMap& map, const hw::sim::World& world, const std::string& title,
                       const std::string& path, const std::vector<Pose2>* trajectory = nullptr,
                       const hw::sim::BaseOptions* base = nullptr, const Vec2* zoom_centre = nullptr,
                       double zoom_size = 0.0, const std::vector<std::pair<Vec2, std::string>>* notes = nullptr,
                       const std::vector<Polygon2>* truth_outlines = nullptr);

/// The same picture without ground truth (a robot's map, a bag's): the view
/// is the known cells of the band layer with a 1 m margin.
void writeHybridMapPng(const world_model::HybridMap& map, const std::string& title, const std::string& path);

}  // namespace trolleybot::eval
