#include "eval/room_eval.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "common/errors.h"
#include "hw/sim/image_io.h"

namespace trolleybot::eval {

RoomScores scoreRooms(const std::vector<int32_t>& labels, const std::vector<int32_t>& gt) {
  if (labels.size() != gt.size())
    throw InputError("room scores", "the segmentation and the ground truth differ in size");
  std::map<std::pair<int, int>, int64_t> overlap;  // (segment, gt room) -> cells
  std::map<int, int64_t> seg_cells, gt_cells;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] <= 0 || gt[i] <= 0) continue;
    ++overlap[{labels[i], gt[i]}];
    ++seg_cells[labels[i]];
    ++gt_cells[gt[i]];
  }
  std::map<int, int64_t> seg_best, gt_best;
  for (const auto& [key, n] : overlap) {
    seg_best[key.first] = std::max(seg_best[key.first], n);
    gt_best[key.second] = std::max(gt_best[key.second], n);
  }
  RoomScores s;
  int64_t seg_total = 0, seg_hit = 0, gt_total = 0, gt_hit = 0;
  for (const auto& [l, n] : seg_cells) {
    s.precision += static_cast<double>(seg_best[l]) / n;
    seg_total += n;
    seg_hit += seg_best[l];
  }
  for (const auto& [g, n] : gt_cells) {
    s.recall += static_cast<double>(gt_best[g]) / n;
    gt_total += n;
    gt_hit += gt_best[g];
  }
  s.rooms_found = static_cast<int>(seg_cells.size());
  s.rooms_gt = static_cast<int>(gt_cells.size());
  if (s.rooms_found) s.precision /= s.rooms_found;
  if (s.rooms_gt) s.recall /= s.rooms_gt;
  s.precision_area = seg_total ? static_cast<double>(seg_hit) / seg_total : 0.0;
  s.recall_area = gt_total ? static_cast<double>(gt_hit) / gt_total : 0.0;
  return s;
}

RoomLabelScores scoreRoomLabels(const world_model::RoomSegmentation& seg, const std::vector<int32_t>& gt,
                                const std::vector<bool>& gt_corridor) {
  if (seg.label.size() != gt.size()) throw InputError("room labels", "the segmentation and the truth differ in size");
  std::map<std::pair<int, int>, int64_t> overlap;  // (gt room, segment) -> cells
  std::map<int, int64_t> seg_cells, gt_cells;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (seg.label[i] > 0) ++seg_cells[seg.label[i]];
    if (gt[i] > 0) ++gt_cells[gt[i]];
    if (seg.label[i] > 0 && gt[i] > 0) ++overlap[{gt[i], seg.label[i]}];
  }
  RoomLabelScores r;
  int correct = 0;
  for (const auto& [g, cells] : gt_cells) {
    int best = 0;
    int64_t best_n = 0;
    for (auto it = overlap.lower_bound({g, 0}); it != overlap.end() && it->first.first == g; ++it)
      if (it->second > best_n) {
        best_n = it->second;
        best = it->first.second;
      }
    ++r.rooms;
    if (!best) continue;
    const double iou = static_cast<double>(best_n) / static_cast<double>(cells + seg_cells[best] - best_n);
    r.matched += iou >= 0.7;
    const bool truth = g < static_cast<int>(gt_corridor.size()) && gt_corridor[g];
    correct += best < static_cast<int>(seg.corridor.size()) && seg.corridor[best] == truth;
  }
  r.label_accuracy = r.rooms ? static_cast<double>(correct) / r.rooms : 0.0;
  return r;
}

namespace {

/// Free / room pixels: white, allowing for maps saved a few levels off 255.
constexpr uint8_t kWhite = 250;

}  // namespace

OccupancyGrid2D occupancyFromImage(const std::string& path, double resolution) {
  const cv::Mat img = hw::sim::readGreyImage(path);
  OccupancyGrid2D g;
  g.resolution = resolution;
  g.width = img.cols;
  g.height = img.rows;
  g.cells.resize(static_cast<size_t>(g.width) * g.height);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c)
      g.cells[static_cast<size_t>(img.rows - 1 - r) * g.width + c] =
          img.at<uint8_t>(r, c) >= kWhite ? Cell::kFree : Cell::kOccupied;
  return g;
}

std::vector<int32_t> roomsFromImage(const std::string& path, int width, int height, int min_room_cells) {
  const cv::Mat img = hw::sim::readGreyImage(path);
  if (img.cols != width || img.rows != height)
    throw InputError(path, "the ground truth is " + std::to_string(img.cols) + " x " + std::to_string(img.rows) +
                               " px, the map " + std::to_string(width) + " x " + std::to_string(height));
  cv::Mat white = img >= kWhite, labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(white, labels, stats, centroids, 4, CV_32S);
  // Specks between separator lines are no rooms (they would count as
  // perfectly recalled rooms in the means).
  std::vector<int> keep(n, 0);
  int kept = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_room_cells) keep[i] = ++kept;
  std::vector<int32_t> out(static_cast<size_t>(width) * height, 0);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) out[static_cast<size_t>(height - 1 - r) * width + c] = keep[labels.at<int>(r, c)];
  return out;
}

void writeRoomImages(const world_model::RoomSegmentation& seg, const std::string& png, const std::string& labels16) {
  const int w = seg.width, h = seg.height;
  if (!png.empty()) {
    cv::Mat img(h, w, CV_8UC3);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const int l = seg.label[static_cast<size_t>(h - 1 - r) * w + c];
        if (l <= 0) {
          img.at<cv::Vec3b>(r, c) = {0, 0, 0};
          continue;
        }
        // A fixed, well-spread colour per label (golden-ratio hues).
        const double hue = std::fmod(l * 0.618033988749895, 1.0) * 180.0;
        cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 150 + (l * 37) % 100, 200 + (l * 17) % 55)), bgr;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        img.at<cv::Vec3b>(r, c) = bgr.at<cv::Vec3b>(0, 0);
      }
    if (!cv::imwrite(png, img)) throw InputError(png, "cannot write the image");
  }
  if (!labels16.empty()) {
    cv::Mat img(h, w, CV_16U);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        img.at<uint16_t>(r, c) =
            static_cast<uint16_t>(std::min(65535, seg.label[static_cast<size_t>(h - 1 - r) * w + c]));
    if (!cv::imwrite(labels16, img)) throw InputError(labels16, "cannot write the label image");
  }
}

RoomScores scoreRoomMap(const std::string& map, const std::string& gt, double resolution,
                        const world_model::RoomSegmentationOptions& options, const std::string& png,
                        const std::string& labels16, world_model::RoomSegmentation* seg_out) {
  const OccupancyGrid2D grid = occupancyFromImage(map, resolution);
  // Ground-truth regions under 0.5 m² are specks, not rooms.
  const std::vector<int32_t> truth =
      roomsFromImage(gt, grid.width, grid.height, static_cast<int>(std::ceil(0.5 / (resolution * resolution))));
  const world_model::RoomSegmentation seg = world_model::segmentRooms(grid, options);
  writeRoomImages(seg, png, labels16);
  if (seg_out) *seg_out = seg;
  return scoreRooms(seg.label, truth);
}

RoomDatasetScores scoreRoomDataset(const std::string& dir, double resolution,
                                   const world_model::RoomSegmentationOptions& options, const std::string& png_dir,
                                   const std::function<void(const RoomDatasetScores::Row&)>& on_row) {
  if (!std::filesystem::is_directory(dir)) throw InputError("--dataset", "'" + dir + "' is not a folder");
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    const std::string suffix = "_gt_segmentation.png";
    if (f.size() > suffix.size() && f.compare(f.size() - suffix.size(), suffix.size(), suffix) == 0)
      names.push_back(f.substr(0, f.size() - suffix.size()));
  }
  std::sort(names.begin(), names.end());
  if (names.empty()) throw InputError("--dataset", "'" + dir + "' holds no NAME_gt_segmentation.png");
  if (!png_dir.empty()) std::filesystem::create_directories(png_dir);
  RoomDatasetScores out;
  for (const std::string variant : {"plain", "furnished"}) {
    double p = 0, r = 0;
    int n = 0;
    for (const auto& name : names) {
      const std::string map = dir + "/" + name + (variant == "plain" ? ".png" : "_furnitures.png");
      if (!std::filesystem::exists(map)) continue;
      const std::string png = png_dir.empty() ? "" : png_dir + "/" + name + "_" + variant + "_rooms.png";
      RoomDatasetScores::Row row{
          name, variant, scoreRoomMap(map, dir + "/" + name + "_gt_segmentation.png", resolution, options, png)};
      if (on_row) on_row(row);
      p += row.scores.precision;
      r += row.scores.recall;
      ++n;
      out.rows.push_back(std::move(row));
    }
    if (variant == "plain") {
      out.plain_maps = n;
      out.plain_precision = n ? p / n : 0.0;
      out.plain_recall = n ? r / n : 0.0;
    } else {
      out.furnished_maps = n;
      out.furnished_precision = n ? p / n : 0.0;
      out.furnished_recall = n ? r / n : 0.0;
    }
  }
  return out;
}

}  // namespace trolleybot::eval
