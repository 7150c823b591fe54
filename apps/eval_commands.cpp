#include "apps/eval_commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "apps/cli_args.h"
#include "apps/params.h"
#include "eval/segmentation_eval.h"

namespace trolleybot::apps {

using eval::median;
using eval::SegmentationCounts;
using eval::SegmentationEvalOptions;
using eval::evaluateSegmentation;
using eval::writeSegmentationPng;

namespace {
const char* kEvalHelp =
    "usage: trolleybot eval segmentation [--worlds office,terminal] [--scans N] [--every S] [--seed K]\n"
    "                                    [--params FILE] [--set KEY=VALUE] [--kdtree] [--png DIR]\n"
    "\n"
    "Drives an oracle sweep through generated worlds and segments one scan every S s of\n"
    "the route (default 2; N per world, default 60), then prints per-class precision and\n"
    "recall against the simulator's point labels and the median time of each stage.\n"
    "--png DIR also writes DIR/segmentation_<world>.png, one segmented scan of each route.\n";

}  // namespace

int runEvalCommand(const std::vector<std::string>& args) {
  if (auto code = helpRequested(args, kEvalHelp)) return *code;
  if (args[0] != "segmentation") throw InputError("trolleybot eval", "unknown evaluation '" + args[0] + "'");
  CliArgs a({args.begin() + 1, args.end()}, {"--worlds", "--scans", "--every", "--seed", "--params", "--set", "--png"}, {"--kdtree"});
  SegmentationEvalOptions o;
  o.scans_per_world = a.getInt("--scans", 60, 1, 100000);
  o.seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  o.scan_period = a.getDouble("--every", o.scan_period, 0.1, 100.0);
  if (a.has("--png")) {
    o.png_dir = a.get("--png");
    std::filesystem::create_directories(o.png_dir);
  }
  if (a.has("--worlds")) {
    o.worlds.clear();
    std::stringstream ss(a.get("--worlds"));
    for (std::string w; std::getline(ss, w, ',');) {
      if (w != "office" && w != "terminal") throw InputError("--worlds", "unknown world '" + w + "'; expected office or terminal");
      o.worlds.push_back(w);
    }
  }
  const Params p = loadParams(a.get("--params", defaultParamsPath()), a.all("--set"));
  world_model::CloudSegmenterOptions seg;
  seg.ground_ceiling = p.world_model.ground_ceiling;
  seg.wall_separator = p.world_model.wall_separator;
  seg.kdtree_membership = a.flag("--kdtree");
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
  std::printf("\nmedian ms per scan: total %.2f (range image %.2f, ground/ceiling %.2f, contour %.2f, polygons %.2f, "
              "membership %.2f)\n",
              median(total), median(ri), median(gc), median(ct), median(pg), median(mb));
  return 0;
}

}  // namespace trolleybot::apps
