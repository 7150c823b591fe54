#pragma once
/// Quality of the cloud segmentation against the simulator's per-point labels
/// (the first stages of the hybrid map): ground+ceiling removal, walls, pillars, trolleys.

#include <functional>
#include <string>
#include <vector>

#include "hw/sim/lidar.h"
#include "hw/sim/simulator.h"
#include "world_model/cloud_segmenter.h"

namespace trolleybot::eval {

struct SegmentationCounts {
  long floor_ceiling_truth = 0, removed = 0, removed_correct = 0;
  long wall_truth = 0, walls_predicted = 0, walls_correct = 0;
  long pillar_truth = 0, pillar_not_in_walls = 0;
  long trolley_truth = 0, trolley_in_non_arch = 0;
  int scans = 0;
  /// Points by ground-truth class (PointClass) and result (SegmentClass).
  long confusion[8][5] = {};  ///< [truth PointClass][SegmentClass]
  void add(const hw::sim::SimScan& truth, const world_model::SegmentedScan& result);
  void add(const SegmentationCounts& other);
  double removalRecall() const { return floor_ceiling_truth ? double(removed_correct) / floor_ceiling_truth : 1.0; }
  double removalPrecision() const { return removed ? double(removed_correct) / removed : 1.0; }
  double wallPrecision() const { return walls_predicted ? double(walls_correct) / walls_predicted : 1.0; }
  double wallRecall() const { return wall_truth ? double(walls_correct) / wall_truth : 1.0; }
  double pillarsKept() const { return pillar_truth ? double(pillar_not_in_walls) / pillar_truth : 1.0; }
  double trolleysKept() const { return trolley_truth ? double(trolley_in_non_arch) / trolley_truth : 1.0; }
  /// The table printed by `trolleybot eval segmentation` (Markdown).
  std::string table() const;
  /// The confusion matrix (ground truth rows, segmentation columns), Markdown.
  std::string confusionTable() const;
};

struct SegmentationEvalOptions {
  std::vector<std::string> worlds{"office", "terminal"};
  int scans_per_world = 60;
  double scan_period = 2.0;  ///< [s] of simulated route between two segmented scans
  uint64_t seed = 1;
  /// A line per world as it is done (null: none).
  std::function<void(const std::string&)> progress;
  /// When set, writes <dir>/segmentation_<world>.png: one scan of each
  /// world's route (the 13th, or the middle one of fewer), segmented, over
  /// the world map.
  std::string png_dir;
};

/// The median the reports quote (the upper one of an even count; 0 when empty).
double median(std::vector<double> values);
/// The nearest-rank q-quantile (q in (0, 1]: 1 is the max); 0 for none.
double percentile(std::vector<double> values, double q);

/// Draws one segmented scan over its world: P_walls blue, P_non_arch green,
/// W_contour outlines, ground-truth trolleys and the robot.
void writeSegmentationPng(const hw::sim::Simulator& sim, const world_model::SegmentedScan& result,
                          const std::string& title, const std::string& path);

/// Drives an oracle sweep through each generated world (seeded; trolleys,
/// two ceiling heights, pillars, furniture) and segments one scan every
/// `scan_period` s of simulated time, up to `scans_per_world`. Also returns the stage
/// timings (ms) of every scan.
SegmentationCounts evaluateSegmentation(const SegmentationEvalOptions& options,
                                        const world_model::CloudSegmenterOptions& segmenter,
                                        std::vector<world_model::SegmentedScan::Timings>* timings = nullptr);

}  // namespace trolleybot::eval
