#pragma once
// The HybridMapper's insides, shared by its four files (and nothing else):
// hybrid_mapper.cpp (scans in, the map out, the layout's scheduling),
// hybrid_mapper_layout.cpp (the room layout's update), hybrid_mapper_frontiers.cpp
// (the frontiers), hybrid_mapper_io.cpp (save / load).

#include <chrono>
#include <deque>
#include <memory>

#include <map>
#include <set>
#include <vector>
#include "common/workers.h"

#include "world_model/cloud_segmenter.h"
#include "world_model/hybrid_mapper.h"
#include "world_model/obstacle_layer.h"
#include "world_model/occupancy_layers.h"
#include "world_model/room_layout.h"

namespace trolleybot::world_model {

/// What the room layout remembers from one update to the next (ids, the
/// rooms frozen, their sizes), on the grid of `label_origin` / `label_width`.
struct LayoutMemory {
  explicit LayoutMemory(const WallLayoutOptions& o) : wall_layout(o) {}
  Vec2 label_origin{0, 0};
  int label_width = 0, label_height = 0;
  std::vector<int32_t> labels;
  std::map<int, int> previous_cells;  ///< room id -> cells at the last update
  std::set<int> frozen;
  int next_room_id = 1;
  WallLayout wall_layout;
};

/// One layout update off the mapper: its input (the grids and obstacle
/// layer in `map`, the near-seen cells, the robot's base), the memory it
/// updates, and its output (`map`'s room_label, rooms, wall segments,
/// frontiers). A function of its input and memory only.
struct LayoutJob {
  explicit LayoutJob(LayoutMemory m) : mem(std::move(m)) {}
  HybridMap map;
  std::vector<uint8_t> near;
  Vec2 base{0, 0};
  LayoutMemory mem;
  double layout_ms = 0.0, frontiers_ms = 0.0;
};

struct HybridMapper::Impl {
  Impl(const WorldModelOptions& o)
      : segmenter(o.segmentation),
        layers(o.occupancy),
        extractor(o.proposals),
        tracker(0.5),
        obstacle_layer(o.obstacles),
        mem(o.wall_layout) {}
  CloudSegmenter segmenter;
  OccupancyLayers layers;
  ObjectProposalExtractor extractor;
  ProposalTracker tracker;
  ObstacleLayer obstacle_layer;
  int since_prune = 0;
  /// A footprint's bounding box (obstacles.confirm_time compares boxes).
  struct FootprintBox {
    Vec2 lo, hi;
  };
  /// Recent scans' obstacle footprints' boxes (stamp, boxes), for
  /// obstacles.confirm_time; not saved (a loaded map confirms anew).
  std::deque<std::pair<double, std::vector<FootprintBox>>> recent_footprints;
  ScanFreeSpace last_free;  ///< the newest pruning scan's free space (clearSeenFree; not saved)
  LayoutMemory mem;
  int since_layout = 0;
  Vec2 last_base{0, 0};  ///< the robot's rear axle at the last scan (frontiers: the free space it is in)
  /// The published labels' grid (map_.room_label): the memory's while no
  /// layout runs on the worker, the last applied one's meanwhile.
  Vec2 pub_origin{0, 0};
  int pub_width = 0, pub_height = 0;
  /// The workers the layout runs on (mapper.layout_thread): the mission
  /// loop's, or the mapper's own when it has none; the layout running there
  /// and the scan count at which it is applied.
  Workers* workers = nullptr;
  std::unique_ptr<Workers> own_workers;
  Workers::Ticket<LayoutJob> pending;
  int apply_at = 0;
};

namespace mapper_internal {

inline double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The diagonal of the points' bounding box.
double extentOf(const std::vector<Vec2>& cells);

/// Moves `labels`, on the grid at `origin` of `width` x `height` cells,
/// onto the grid of `g` (grown: same resolution, cells aligned).
void moveLabels(const OccupancyGrid2D& g, std::vector<int32_t>* labels, Vec2* origin, int* width, int* height);

/// The map's frontiers from its grids and rooms (hybrid_mapper_frontiers.cpp).
void computeFrontiers(const WorldModelOptions& o, const std::vector<uint8_t>& near, const Vec2& base, HybridMap* map);

/// One layout update (hybrid_mapper_layout.cpp): `map`'s room labels, rooms,
/// wall segments and frontiers from its grids, `mem` updated; reads nothing
/// else, so it may run on another thread.
void runLayout(const WorldModelOptions& o, const std::vector<uint8_t>& near, const Vec2& base, LayoutMemory* mem,
               HybridMap* map, double* layout_ms, double* frontiers_ms);

}  // namespace mapper_internal
}  // namespace trolleybot::world_model
