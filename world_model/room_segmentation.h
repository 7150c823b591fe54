#pragma once
/// Room segmentation of an occupancy grid (paper Sec. III-B's room layout;
/// the method is ours, in the family of the distance-transform and Voronoi
/// segmentations surveyed by Bormann et al. 2016, "Room segmentation:
/// survey, implementation, and analysis"):
///
/// 1. Furniture out of the way: obstacle islands (occupied components that
///    do not touch the grid's border) no larger than a piece of furniture
///    are treated as free for the partition (they would otherwise cut rooms
///    into pieces); their cells stay unlabelled.
/// 2. Immersion with persistence: the free cells in order of decreasing
///    distance to an obstacle (the distance transform); a cell next to no
///    region starts one at its peak, a cell next to one joins it, and where
///    regions meet they merge unless the meeting is a door — at a level of
///    at most max_door_width / 2 and below door_ratio times the smaller
///    region's peak (a narrowing much narrower than the smaller room). The
///    boundaries settle where the free space is narrowest.
/// 3. Clean-up: segments smaller than `min_room_area` join the neighbour
///    they share the longest border with.
/// 4. Labels (the paper's rule): a room touching more than three others is
///    a corridor, otherwise a separate room.
///
/// Pure function of the grid and the options. The ipa benchmark figures are
/// in docs/rooms.md (`trolleybot eval rooms --dataset DIR`).

#include <cstdint>
#include <string>
#include <vector>

#include "common/occupancy_grid.h"

namespace trolleybot::world_model {

struct RoomSegmentationOptions {
  double max_furniture_area = 4.0;    ///< [m²] obstacle islands up to this are furniture
  double max_furniture_extent = 3.0;  ///< [m] ... and no longer than this (a free-standing wall is structure)
  /// A free-standing piece of wall is structure even when it is no larger
  /// than furniture: an island at least `wall_piece_min_length` long (its
  /// box's diagonal) and at most `wall_piece_max_thickness` thick on
  /// average (area / length) — a door's jamb cut off from its wall, the
  /// short wall between two passages; nine tenths of its cells must be
  /// occupied (seen), as a LiDAR shadow's unknown cells are long and thin
  /// too. 0 = off (every furniture-sized island is furniture).
  double wall_piece_min_length = 1.0;     ///< [m]
  double wall_piece_max_thickness = 0.3;  ///< [m]
  double min_core_area = 0.5;             ///< [m²] regions smaller than this when they meet always merge
  double min_room_area = 3.0;             ///< [m²] smaller segments merge into a neighbour
  double max_door_width = 2.0;            ///< [m] wider narrowings are no door
  double door_ratio = 0.7;          ///< a narrowing is a door below this share of the smaller room's peak distance
  int corridor_min_neighbours = 3;  ///< the paper's rule: more neighbours than this make a corridor
  /// Two rooms are neighbours (the paper's "shares edges") when their
  /// border is at least this long: a hole of a cell or two in a wall
  /// layer's wall is no shared edge. 0 = any touch.
  double min_shared_border = 0.3;  ///< [m]
  /// Doors from the wall geometry: a gap from a straight wall's end, along
  /// its line, to the next wall, at least `min_wall_gap` wide and at most
  /// `max_wall_gap` (the wall met runs on along the line) or
  /// `max_corner_gap` (it runs across), is closed before the partition.
  /// max_wall_gap 0 = off. 5.5 m: a terminal's halls open onto each other
  /// through passages of about 5 m.
  double max_wall_gap = 5.5;    ///< [m] to the next piece of the same wall (along the line)
  double max_corner_gap = 3.5;  ///< [m] to a wall across the line (a door beside a corner)
  /// Refit a wall end's direction on four radii of the wall (three passes):
  /// needed for gaps of metres (the 0.5 m fit can be 6° off on a ragged
  /// wall). With it and max_wall_gap 5.5 m a terminal's halls split into
  /// rooms (docs/rooms.md).
  bool refit_wall_direction = true;
  double min_wall_gap = 0.3;     ///< [m]
  double wall_end_radius = 0.5;  ///< [m] the neighbourhood that tells a wall's end and direction
  bool isValid(std::string* why) const;
};

struct RoomSegmentation {
  int width = 0, height = 0;   ///< the grid's
  std::vector<int32_t> label;  ///< per cell, row-major like the grid: 0 = not free, 1..rooms = room
  int rooms = 0;
  int furniture_islands = 0;    ///< obstacle islands ignored as furniture
  int wall_gaps = 0;            ///< door lines drawn from wall ends (max_wall_gap)
  std::vector<bool> corridor;   ///< per room (index 1..rooms): labelled corridor by the paper's rule
  std::vector<int> neighbours;  ///< per room: how many rooms it touches
};

/// Whether a connected blob of cells — `area` cells in a `box_w` x `box_h`
/// cell bounding box, touching the grid's border or not — is small enough
/// to be furniture (`max_furniture_area`, `max_furniture_extent`): an
/// obstacle island the partition ignores, or a patch of unknown space no
/// larger than a piece of furniture's shadow.
bool furnitureSized(int64_t area, int box_w, int box_h, bool touches_border, double resolution,
                    const RoomSegmentationOptions& options);

/// Whether an obstacle island — `area` cells in a `box_w` x `box_h` cell
/// box — is shaped like a piece of wall (`wall_piece_min_length`,
/// `wall_piece_max_thickness`): long and thin, structure however small.
bool wallPieceShaped(int64_t area, int box_w, int box_h, double resolution, const RoomSegmentationOptions& options);

/// The unseen parts of walls: gaps along a straight wall's line (the rule of
/// `max_wall_gap`, pieces of the same wall met along the line only) that
/// run through unknown cells, as a mask over the grid's cells (1 = on such
/// a gap). A wall behind furniture standing against it is never seen; the
/// shadow there joins the unknown outside through the gap and looks like a
/// frontier (HybridMapper, `frontiers.close_unseen_wall_gaps`).
std::vector<uint8_t> unseenWallGaps(const OccupancyGrid2D& grid, const RoomSegmentationOptions& options = {});

/// Per room id 0..max_id: how many other rooms it shares a border with of
/// at least `min_border_cells` cells (8-neighbour pairs across the border,
/// a third per cell of border), over the box [x0, x1] x [y0, y1] of a
/// `width`-wide row-major label grid (0 = no room).
std::vector<int> roomNeighbourCounts(const int32_t* label, int width, int x0, int y0, int x1, int y1, int max_id,
                                     double min_border_cells);

/// Free cells are partitioned; occupied and unknown cells get label 0.
/// Throws InputError for invalid options.
RoomSegmentation segmentRooms(const OccupancyGrid2D& grid, const RoomSegmentationOptions& options = {});

/// segmentRooms on a grid `factor` times coarser (a coarse cell is free when
/// all its cells are, occupied when any is), its labels carried back to the
/// grid's free cells: those inside a free coarse cell take its label, the
/// rest (along walls and unknown edges) the label reached first through free
/// cells (4-neighbours, breadth first from the labelled cells in row order).
/// About factor² fewer cells to segment; doors narrow by up to factor - 1
/// cells. factor 1 is segmentRooms.
RoomSegmentation segmentRoomsCoarse(const OccupancyGrid2D& grid, int factor,
                                    const RoomSegmentationOptions& options = {});

}  // namespace trolleybot::world_model
