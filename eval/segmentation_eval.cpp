#include "eval/segmentation_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "hw/sim/render.h"
#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"

namespace trolleybot::eval {

using hw::sim::PointClass;
using world_model::SegmentClass;

void SegmentationCounts::add(const hw::sim::SimScan& truth, const world_model::SegmentedScan& r) {
  ++scans;
  for (size_t i = 0; i < truth.labels.size() && i < r.label.size(); ++i) {
    const PointClass t = truth.labels[i];
    const SegmentClass s = r.label[i];
    if (t == PointClass::kNone) continue;
    ++confusion[static_cast<int>(t)][static_cast<int>(s)];
    const bool removed_here = s == SegmentClass::kGround || s == SegmentClass::kCeiling;
    const bool fc = t == PointClass::kFloor || t == PointClass::kCeiling;
    floor_ceiling_truth += fc;
    removed += removed_here;
    removed_correct += removed_here && fc;
    wall_truth += t == PointClass::kWall;
    walls_predicted += s == SegmentClass::kWall;
    walls_correct += s == SegmentClass::kWall && t == PointClass::kWall;
    if (t == PointClass::kPillar) {
      ++pillar_truth;
      pillar_not_in_walls += s != SegmentClass::kWall;
    }
    if (t == PointClass::kTrolley) {
      ++trolley_truth;
      trolley_in_non_arch += s == SegmentClass::kNonArch;
    }
  }
}

void SegmentationCounts::add(const SegmentationCounts& o) {
  floor_ceiling_truth += o.floor_ceiling_truth;
  removed += o.removed;
  removed_correct += o.removed_correct;
  wall_truth += o.wall_truth;
  walls_predicted += o.walls_predicted;
  walls_correct += o.walls_correct;
  pillar_truth += o.pillar_truth;
  pillar_not_in_walls += o.pillar_not_in_walls;
  trolley_truth += o.trolley_truth;
  trolley_in_non_arch += o.trolley_in_non_arch;
  scans += o.scans;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 5; ++j) confusion[i][j] += o.confusion[i][j];
}

std::string SegmentationCounts::confusionTable() const {
  std::ostringstream os;
  os << "| truth \\ result | invalid | ground | ceiling | wall | non-arch |\n|---|---|---|---|---|---|\n";
  for (int i = 1; i < 8; ++i) {
    os << "| " << hw::sim::toString(static_cast<PointClass>(i));
    for (int j = 0; j < 5; ++j) os << " | " << confusion[i][j];
    os << " |\n";
  }
  return os.str();
}

std::string SegmentationCounts::table() const {
  char buf[2048];
  std::snprintf(buf, sizeof(buf),
                "| class | precision | recall | points (truth) | target |\n"
                "|---|---|---|---|---|\n"
                "| ground + ceiling removed | %.4f | %.4f | %ld | P >= 0.98, R >= 0.99 |\n"
                "| walls (P_walls vs wall) | %.4f | %.4f | %ld | P >= 0.95, R >= 0.90 |\n"
                "| pillar points not in P_walls | | %.4f | %ld | >= 0.90 |\n"
                "| trolley points in P_non_arch | | %.4f | %ld | >= 0.98 |\n",
                removalPrecision(), removalRecall(), floor_ceiling_truth, wallPrecision(), wallRecall(), wall_truth,
                pillarsKept(), pillar_truth, trolleysKept(), trolley_truth);
  return std::string(buf) + "\n" + std::to_string(scans) + " scans\n";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::max(1.0, std::ceil(q * v.size())));
  return v[std::min(v.size(), rank) - 1];
}

void writeSegmentationPng(const hw::sim::Simulator& sim, const world_model::SegmentedScan& result,
                          const std::string& title, const std::string& path) {
  const Scan& scan = sim.lastScan()->scan;
  hw::sim::WorldRenderer r(sim.world());
  // Around the sensor: the scan's reach, not the whole building.
  r.zoomTo(sim.pose().position(), 2.4 * sim.options().lidar.max_range);
  r.drawWorld();
  auto points = [&](const std::vector<int>& idx) {
    std::vector<Vec2> v;
    v.reserve(idx.size());
    const world_model::ScanToMap to_map(scan);
    for (int i : idx) v.push_back(to_map(scan.points[i]).head<2>());
    return v;
  };
  for (const Polygon2& poly : result.wall_polygons) r.drawOutline(poly, {160, 60, 20}, 1, "wall polygon W_contour");
  r.drawPoints(points(result.walls), {230, 120, 30}, 1, "P_walls");
  r.drawPoints(points(result.non_arch), {40, 170, 40}, 1, "P_non_arch");
  r.drawTrolleys(sim.trolleys());
  r.drawRobot(sim.pose(), sim.options().robot.base);
  r.drawTitle(title);
  r.save(path);
}

SegmentationCounts evaluateSegmentation(const SegmentationEvalOptions& options,
                                        const world_model::CloudSegmenterOptions& segmenter,
                                        std::vector<world_model::SegmentedScan::Timings>* timings) {
  const world_model::CloudSegmenter seg(segmenter);
  SegmentationCounts total;
  for (const auto& kind : options.worlds) {
    const int trolleys = kind == "terminal" ? 10 : 6;
    const std::string spec =
        "gen:" + kind + "?seed=" + std::to_string(options.seed) + "&trolleys=" + std::to_string(trolleys);
    const hw::sim::World world = hw::sim::loadWorld(spec);
    hw::sim::Simulator sim(world, hw::sim::SimOptions{}, options.seed);
    SegmentationCounts here;
    auto take = [&](const hw::sim::Simulator& s) {
      if (here.scans >= options.scans_per_world || !s.lastScan()) return;
      const world_model::SegmentedScan r = seg.segment(s.lastScan()->scan);
      if (!options.png_dir.empty() && here.scans == std::min(options.scans_per_world / 2, 12))
        writeSegmentationPng(s, r, kind + ": P_walls blue, P_non_arch green, W_contour outlines",
                             options.png_dir + "/segmentation_" + kind + ".png");
      here.add(*s.lastScan(), r);
      if (timings) timings->push_back(r.timings);
    };
    take(sim);
    hw::sim::runCoverageSweep(sim, 4000.0, 0.99, take, options.scan_period,
                              [&](const hw::sim::Simulator&) { return here.scans < options.scans_per_world; });
    if (options.progress) {
      char line[256];
      std::snprintf(line, sizeof line, "%s: %d scans along %.0f s of the route (coverage %.1f %%)", spec.c_str(),
                    here.scans, sim.clock().now(), 100.0 * sim.coverage().fraction());
      options.progress(line);
    }
    total.add(here);
  }
  return total;
}

}  // namespace trolleybot::eval
