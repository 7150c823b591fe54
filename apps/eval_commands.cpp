#include "apps/eval_commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "apps/cli_args.h"
#include "apps/params.h"
#include "eval/segmentation_eval.h"

namespace trolleybot::apps {

using eval::evaluateSegmentation;
using eval::median;
using eval::SegmentationCounts;
using eval::SegmentationEvalOptions;

namespace {

int evalSegmentation(const CliArgs& a) {
  SegmentationEvalOptions o;
  o.scans_per_world = a.getInt("--scans", 60, 1, 100000);
  o.seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  o.scan_period = a.getDouble("--every", o.scan_period, 0.1, 100.0);
  if (a.has("--png")) {
    o.png_dir = a.get("--png");
    std::error_code ec;
    std::filesystem::create_directories(o.png_dir, ec);
    if (ec || !std::filesystem::is_directory(o.png_dir))
      throw InputError("--png", "cannot create the folder '" + o.png_dir + "'");
  }
  if (a.has("--worlds")) {
    o.worlds.clear();
    std::stringstream ss(a.get("--worlds"));
    for (std::string w; std::getline(ss, w, ',');) {
      if (w != "office" && w != "terminal")
        throw InputError("--worlds", "unknown world '" + w + "'; expected office or terminal");
      o.worlds.push_back(w);
    }
    if (o.worlds.empty()) throw InputError("--worlds", "names no world; expected office, terminal or office,terminal");
  }
  const Params p = loadParams(a.get("--params"), a.all("--set"));
  world_model::CloudSegmenterOptions seg = p.world_model.segmentation;
  if (a.flag("--kdtree")) seg.kdtree_membership = true;
  std::vector<world_model::SegmentedScan::Timings> t;
  const SegmentationCounts c = evaluateSegmentation(o, seg, &t);
  std::printf("\n%s\n%s", c.table().c_str(), c.confusionTable().c_str());
  std::vector<double> total, ri, gc, ct, pg, mb;
  for (const auto& x : t) {
    total.push_back(x.total_ms);
    ri.push_back(x.range_image_ms);
    gc.push_back(x.ground_ceiling_ms);
    ct.push_back(x.contour_ms);
    pg.push_back(x.polygons_ms);
    mb.push_back(x.membership_ms);
  }
  std::printf(
      "\nmedian ms per scan: total %.2f (range image %.2f, ground/ceiling %.2f, contour %.2f, polygons %.2f, "
      "membership %.2f)\n",
      median(total), median(ri), median(gc), median(ct), median(pg), median(mb));
  return 0;
}

}  // namespace

int runEvalCommand(const std::vector<std::string>& args) {
  std::vector<OptionDoc> options{
      {"--worlds", "LIST", "office, terminal or office,terminal (default both)"},
      {"--scans", "N", "scans per world (default 60)"},
      {"--every", "S", "one scan every S s of the route (default 2)"},
      {"--seed", "K", "world and noise seed (default 1)"},
      {"--kdtree", "", "wall membership by the paper's KD-tree instead of the raster"},
      {"--png", "DIR", "also write DIR/segmentation_<world>.png, one segmented scan of each route"}};
  for (auto& o : parameterOptions()) options.push_back(o);
  static const CommandGroup group{
      "eval",
      "Evaluations against the simulator's ground truth.",
      {{CommandSpec{"eval segmentation", "", "cloud segmentation quality against the simulator's point labels",
                    "Drives an oracle sweep through generated worlds and segments one scan every S s of the\n"
                    "route, then prints per-class precision and recall, the confusion table and the median\n"
                    "time of each stage.",
                    0, 0, options},
        &evalSegmentation}},
      ""};
  return group.run(args);
}

}  // namespace trolleybot::apps
