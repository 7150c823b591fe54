#pragma once
/// The hybrid map (paper Sec. III; DESIGN.md stages 1-5) and the mapper that
/// keeps it: every scan is masked (the robot's own body and the trolley it
/// holds), segmented (CloudSegmenter), inserted into the 2D occupancy layers
/// (OccupancyLayers) and clustered into object proposals and obstacles
/// (ObjectProposalExtractor); proposals outside the camera's frustum are
/// tracked (ProposalTracker; those inside are left to the camera, as in the
/// paper). Every `layout_every`-th scan the room layout (segmentRooms on the
/// walls-only layer, ids kept from update to update) and the frontiers are
/// recomputed. Deterministic: the map is a function of the scans in order and
/// of the calls that judge, remove or clear.
///
/// Room ids and stability: each new segment takes the id of the previous
/// room it overlaps most (largest overlaps first, one segment per id; an
/// overlap must cover a third of the smaller of the two); the others get new
/// ids. A room with no frontier in it whose area changed by less than
/// `complete_area_change` is complete: from then on its cells and id are
/// frozen, and a later segmentation only adds new rooms around it.
///
/// Layout geometry: each room's polygon is traced from its cells (a frozen
/// room's therefore stays as it is), and the wall segments are fitted to the
/// walls layer and associated with the kept ones (WallLayout).
///
/// Frontiers: free cells of the band layer 4-adjacent to unknown space that
/// can hold a disc of `min_unknown_width` (a morphological opening of the
/// unknown cells; outside the grid counts as unknown), with no occupied
/// 8-neighbour, grouped 8-connected, pieces shorter than `min_length`
/// dropped and longer than `split_length` split; each has its target cell
/// and the id of the room it lies in. An unknown pocket that the opening
/// keeps but that is enclosed by known cells gives frontiers only when it
/// holds at least `min_pocket_area` (the part of a room seen only through
/// its door does; the shadow behind a cabinet does not).

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/occupancy_grid.h"
#include "common/robot_model.h"
#include "common/scan.h"
#include "world_model/object_proposals.h"
#include "world_model/obstacle_layer.h"
#include "world_model/options.h"

namespace trolleybot {
class Workers;
}

namespace trolleybot::world_model {

struct MapRoom {
  int id = 0;
  bool corridor = false;  ///< the paper's rule (more than corridor_min_neighbours neighbours)
  int neighbours = 0;     ///< rooms it touches
  int cells = 0;          ///< its free cells in the layout
  Vec2 centroid{0, 0};    ///< of its cells
  bool complete = false;  ///< frozen: no frontier in it, area stable
  Polygon2 polygon;       ///< M_layout^room: the outline of its cells (roomPolygons), counter-clockwise
};

struct Frontier {
  Vec2 target{0, 0};        ///< a frontier cell near the piece's middle
  std::vector<Vec2> cells;  ///< cell centres
  int room = 0;             ///< id of the room at the target (0: none)
  /// [m²] the unknown beside it is a pocket enclosed by known cells of this
  /// area (the shadow of furniture, the unseen part of a room); negative: it
  /// reaches the unknown outside of the map. Not saved (a loaded map's
  /// frontiers say -1 until the next layout update).
  double pocket_area = -1.0;
  double length() const;  ///< [m] about cells x resolution
};

struct HybridMap {
  OccupancyGrid2D band;                     ///< walls and obstacles in the robot's height band (planning)
  OccupancyGrid2D walls;                    ///< walls only (layout); same geometry as `band`
  std::vector<int32_t> room_label;          ///< per cell of `walls`: room id, 0 none (as of the last layout update)
  std::vector<MapRoom> rooms;               ///< by ascending id
  std::vector<WallSegment> wall_segments;   ///< M_layout^wall (WallLayout), as of the last layout update
  std::vector<TrackedProposal> proposals;   ///< every track with its state
  std::vector<Polygon2> obstacles;          ///< this scan's non-proposal P_non_arch footprints (map frame)
  std::vector<MapObstacle> obstacle_layer;  ///< the global polygonal obstacle layer (fused, pruned)
  std::vector<Frontier> frontiers;
  int scans = 0;
  int layout_updates = 0;
  int version = 0;     ///< changes whenever the grids change (every scan, clearArea)
  double stamp = 0.0;  ///< [s] of the last scan

  /// Distance from p to the nearest obstacle of the layer or occupied cell of
  /// the walls layer (0 inside either), up to `max_range`.
  double clearance(const Vec2& p, double max_range = 2.0) const;
  /// The room id at p (0 when none or outside).
  int roomAt(const Vec2& p) const;
  const MapRoom* room(int id) const;
};

struct MapperStageTimes {
  double mask_ms = 0, segmentation_ms = 0, occupancy_ms = 0, objects_ms = 0, obstacles_ms = 0, layout_ms = 0,
         frontiers_ms = 0, total_ms = 0;
  int env_points = 0;
  int polygons = 0;             ///< P_non_arch polygons (proposals + obstacles) of the scan
  int masked_points = 0;        ///< returns of the robot and its load removed
  bool layout_ran = false;      ///< the layout update started on this scan (here or on the worker)
  bool layout_applied = false;  ///< a layout update came into the map on this scan (layout_ms, frontiers_ms: its)
  double layout_wait_ms = 0;    ///< waiting for the worker's layout on this scan
};

/// A scan's update up to what reads the map (HybridMapper::prepare):
/// masked, segmented, its objects extracted. A pure function of the scan
/// and the load state, so it may be computed on another thread while the
/// map is read (the executive's pipelined mapping).
struct PreparedScan {
  Scan scan;             ///< masked
  bool holding = false;  ///< the load state the scan was taken with
  bool valid = false;    ///< false: empty or with a non-finite pose (only counted as a warning)
  SegmentedScan segmented;
  ObjectExtraction objects;
  MapperStageTimes times;  ///< mask, segmentation, objects
};

class HybridMapper {
 public:
  /// Throws InputError for invalid options.
  HybridMapper(const WorldModelOptions& options, const RobotModel& robot);
  ~HybridMapper();
  HybridMapper(HybridMapper&&) noexcept;
  HybridMapper& operator=(HybridMapper&&) noexcept;

  /// One scan. `holding` says whether the gripper holds a trolley (its
  /// returns are masked and the camera, blocked, judges nothing: no
  /// proposal is left to it). A scan whose pose is not finite or that is
  /// empty changes nothing but the warning count. Never throws for bad data.
  const HybridMap& update(const Scan& scan, bool holding = false);
  /// update() in two parts: `prepare` reads nothing the mapper changes (it
  /// may run on another thread while the map is read or while an earlier
  /// scan is integrated); `integrate` changes the map. update(s, h) is
  /// integrate(prepare(s, h)) to the bit.
  PreparedScan prepare(const Scan& scan, bool holding = false) const;
  const HybridMap& integrate(PreparedScan prepared);
  /// Recomputes the room layout and frontiers now (also done every
  /// layout_every-th scan), after applying one still on the worker.
  void updateLayout();
  /// Applies the layout update running on the worker thread, if any (it is
  /// otherwise applied mapper.layout_lag scans after it started).
  void finishLayout();
  /// Layout updates run on `workers` from now on (null: the mapper's own
  /// thread); one still running is applied first.
  void setWorkers(Workers* workers);
  const HybridMap& map() const { return map_; }
  const MapperStageTimes& lastTimes() const { return times_; }

  /// The camera's verdict on proposal `id` (ProposalTracker::judge), or a
  /// first look that saw nothing (inspected).
  bool judgeProposal(int id, ProposalState state);
  /// A collected trolley leaves the map.
  bool removeProposal(int id);
  /// Marks the cells inside `area` free in both layers (the place a grasped
  /// trolley stood: it moves with the robot now).
  void clearArea(const Polygon2& area);
  /// Clears what the map holds and the newest scan no longer sees (Nav2's
  /// clear-costmap recovery, kept to evidence): within `radius` of
  /// `centre` and beyond obstacles.prune_min_range of the sensor, the band
  /// layer's occupied cells and the obstacle-layer polygons that lie
  /// short of the first band-height return of that scan's beams (its free
  /// space, seen from its sensor; the newest scan the obstacle layer was
  /// pruned with, at most obstacles.prune_every scans old) — a person who
  /// stood there, a trolley pushed away. Returns the cells cleared (0
  /// before the first such scan).
  int clearSeenFree(const Vec2& centre, double radius);

  /// Saves to / loads from a directory (hybrid_map.txt + layers); a loaded
  /// mapper gives the same map and continues identically. Throws
  /// InputError naming the file and line for a malformed save. Saving
  /// applies a layout update still on the worker first (finishLayout).
  void save(const std::string& dir);
  static HybridMapper load(const std::string& dir, const WorldModelOptions& options, const RobotModel& robot);
  /// save() and load() on streams (hybrid_map.txt's text, layers.bin's
  /// bytes; the names are for the errors). write() changes nothing: it
  /// needs no layout update on the worker (layoutPending() false), so that
  /// a mission journalled as it goes decides as one that is not.
  void write(std::ostream& text, std::ostream& bin) const;
  static HybridMapper read(std::istream& text, const std::string& text_name, std::istream& bin,
                           const std::string& bin_name, const WorldModelOptions& options, const RobotModel& robot);
  /// A layout update is running on the worker (write() must wait for a later scan).
  bool layoutPending() const;
  /// Band cells forgotten so far (occupancy.forget_moved_after).
  long forgottenCells() const;
  /// The occupied cells inside `area`, and those hit `after` seconds or more
  /// after they were seen free from near (OccupancyLayers::appearedInside).
  struct Appearance {
    int occupied = 0, appeared = 0;
  };
  Appearance appearedIn(const Polygon2& area, double after) const;
  /// Per cell of `like`: 1 where the LiDAR has not seen it from near since
  /// the scan stamp `since` (OccupancyLayers::notSeenNearSince).
  std::vector<uint8_t> notSeenNearSince(double since, const OccupancyGrid2D& like) const;

  int warnings() const { return warnings_; }
  const WorldModelOptions& options() const { return options_; }

 private:
  struct Impl;
  void refreshMap();
  void launchLayout();
  void applyLayout();
  /// Of a scan's obstacle footprints, those that stood still (obstacles.confirm_time).
  std::vector<Polygon2> confirmedFootprints(std::vector<Polygon2> footprints, double stamp);
  void updateObstacleLayer(const Scan& scan, const Pose2& base, const ObjectExtraction& tracked,
                           const std::vector<int>& ids, const std::vector<Polygon2>& in_view);
  /// [m] an obstacle footprint whose centre lies this near a pending or
  /// confirmed proposal is part of that trolley candidate, not an obstacle.
  static constexpr double kCandidateRadius = 0.6;
  WorldModelOptions options_;
  RobotModel robot_;
  std::unique_ptr<Impl> impl_;
  HybridMap map_;
  MapperStageTimes times_;
  int warnings_ = 0;
};

/// Masks (range 0, point NaN) every return of `scan` inside the robot's
/// footprint grown by `body_margin`, or the held load's grown by `margin`
/// when `holding`, below the top of the body / load. The body's margin is
/// small: a wall or door jamb that close must still be seen (and stop the
/// robot); a held trolley sits less exactly. Returns how many were masked.
int maskSelf(Scan* scan, const RobotModel& robot, bool holding, double margin, double body_margin = 0.03);

/// The camera's field of view (range and horizontal angle) from the camera
/// at the gripper point of `base`.
bool inCameraView(const RobotModel& robot, const Pose2& base, const Vec2& p);

}  // namespace trolleybot::world_model
