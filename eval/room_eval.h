#pragma once
/// Room segmentation against ground truth, as in the ipa room-segmentation
/// benchmark (Bormann et al. 2016): every ground-truth room is matched to the
/// segment that covers most of it (recall: the covered fraction) and every
/// segment to the room it lies in most (precision), averaged over rooms, and
/// area-weighted too. Maps are the ipa PNGs: white free, everything else
/// occupied; ground truth: white regions separated by black lines.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/occupancy_grid.h"
#include "world_model/room_segmentation.h"

namespace trolleybot::eval {

struct RoomScores {
  double precision = 0.0, recall = 0.0;            ///< means over segments / over GT rooms
  double precision_area = 0.0, recall_area = 0.0;  ///< area-weighted
  int rooms_found = 0, rooms_gt = 0;
};

/// `labels` and `gt`: per cell, 0 = none; the same size.
RoomScores scoreRooms(const std::vector<int32_t>& labels, const std::vector<int32_t>& gt);

/// Ground-truth rooms matched by a segment with IoU >= 0.7, and the
/// room/corridor label of each GT room's best segment against its truth.
struct RoomLabelScores {
  int matched = 0, rooms = 0;
  double label_accuracy = 0.0;  ///< over the GT rooms (best segment by overlap)
};
/// `gt_corridor[k]`: GT room k (1-based) is a corridor.
RoomLabelScores scoreRoomLabels(const world_model::RoomSegmentation& seg, const std::vector<int32_t>& gt,
                                const std::vector<bool>& gt_corridor);

/// The PNG as a grid (row 0 of the image is the top, the grid's y is up);
/// InputError for an unreadable or empty image.
OccupancyGrid2D occupancyFromImage(const std::string& path, double resolution);
/// Ground-truth rooms: the 4-connected white regions of the image of at
/// least `min_room_cells` pixels (smaller ones are specks between separator
/// lines), in the grid's orientation. InputError when its size is not
/// width x height.
std::vector<int32_t> roomsFromImage(const std::string& path, int width, int height, int min_room_cells = 1);

/// A colour picture of a segmentation (rooms in distinct colours, occupied
/// black); `labels16`: a 16-bit label image (0 = not free, k = room k), in
/// the image's orientation. Either path may be empty.
void writeRoomImages(const world_model::RoomSegmentation& seg, const std::string& png, const std::string& labels16);

/// One plan of a dataset scored: a NAME.png (or NAME_furnitures.png) with its
/// NAME_gt_segmentation.png, segmented at `resolution` [m/pixel].
RoomScores scoreRoomMap(const std::string& map, const std::string& gt, double resolution,
                        const world_model::RoomSegmentationOptions& options, const std::string& png = "",
                        const std::string& labels16 = "", world_model::RoomSegmentation* seg_out = nullptr);

/// A dataset folder of ipa plans (`trolleybot eval rooms --dataset`): every
/// NAME with a NAME_gt_segmentation.png, its plain and its furnished plan.
struct RoomDatasetScores {
  struct Row {
    std::string name, variant;  ///< variant: plain | furnished
    RoomScores scores;
  };
  std::vector<Row> rows;
  double plain_precision = 0.0, plain_recall = 0.0, furnished_precision = 0.0, furnished_recall = 0.0;  ///< means
  int plain_maps = 0, furnished_maps = 0;
};
/// InputError when `dir` is no folder or holds no ground truth. `png_dir`:
/// where to draw each segmentation (empty: nowhere); `on_row` is told each
/// row as it is scored (progress).
RoomDatasetScores scoreRoomDataset(const std::string& dir, double resolution,
                                   const world_model::RoomSegmentationOptions& options, const std::string& png_dir = "",
                                   const std::function<void(const RoomDatasetScores::Row&)>& on_row = {});

}  // namespace trolleybot::eval
