#include "apps/eval_commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "apps/cli_args.h"
#include "apps/map_commands.h"
#include "apps/params.h"
#include "eval/room_eval.h"
#include "eval/segmentation_eval.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/world_io.h"
#include "world_model/room_segmentation.h"

namespace trolleybot::apps {

using eval::evaluateSegmentation;
using eval::median;
using eval::SegmentationCounts;
using eval::SegmentationEvalOptions;

namespace {

int evalSegmentation(const CliArgs& a) {
  SegmentationEvalOptions o;
  o.progress = [](const std::string& line) {
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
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

/// One map against its ground truth: the scores, and the pictures asked for.
eval::RoomScores scoreMap(const std::string& map, const std::string& gt, double resolution, const std::string& png,
                          const std::string& labels, const world_model::RoomSegmentationOptions& options,
                          world_model::RoomSegmentation* seg_out = nullptr) {
  return eval::scoreRoomMap(map, gt, resolution, options, png, labels, seg_out);
}

/// A world with ground-truth rooms (the generators'): its complete map
/// (walls and every obstacle below the robot's body, at 5 cm) segmented and
/// scored, with the room/corridor labels.
int evalRoomsOfWorld(const CliArgs& a, const std::string& spec) {
  const Params p = loadParams(a.get("--params"), a.all("--set"));
  const hw::sim::World world = hw::sim::loadWorld(spec);
  if (world.rooms.empty()) throw InputError(spec, "the world has no ground-truth rooms (the generators' worlds do)");
  if (a.has("--png")) prepareOutputFile("--png", a.get("--png"), {".png"});
  if (a.has("--labels")) prepareOutputFile("--labels", a.get("--labels"), {".png"});
  const OccupancyGrid2D grid = hw::sim::blockingGrid(world, p.robot.base, 0.05, false);
  std::vector<int32_t> truth(grid.cells.size(), 0);
  std::vector<bool> corridor(world.rooms.size() + 1, false);
  for (size_t k = 0; k < world.rooms.size(); ++k)
    corridor[k + 1] = world.rooms[k].kind == hw::sim::GroundTruthRoom::Kind::kCorridor;
  for (int y = 0; y < grid.height; ++y)
    for (int x = 0; x < grid.width; ++x)
      for (size_t k = 0; k < world.rooms.size(); ++k)
        if (pointInPolygon(world.rooms[k].polygon, grid.center(x, y))) {
          truth[static_cast<size_t>(y) * grid.width + x] = static_cast<int32_t>(k + 1);
          break;
        }
  const world_model::RoomSegmentation seg = world_model::segmentRooms(grid, p.world_model.rooms);
  eval::writeRoomImages(seg, a.get("--png", ""), a.get("--labels", ""));
  const eval::RoomScores s = eval::scoreRooms(seg.label, truth);
  const eval::RoomLabelScores l = eval::scoreRoomLabels(seg, truth, corridor);
  int corridors = 0;
  for (int k = 1; k <= seg.rooms; ++k) corridors += seg.corridor[k];
  std::printf("precision: %.4f\nrecall: %.4f\nrooms matched: %d/%d\nlabel accuracy: %.4f\nrooms: %d (%d corridors)\n",
              s.precision, s.recall, l.matched, l.rooms, l.label_accuracy, seg.rooms, corridors);
  if (a.has("--png")) std::printf("wrote %s\n", a.get("--png").c_str());
  if (a.has("--labels")) std::printf("wrote %s\n", a.get("--labels").c_str());
  return 0;
}

int evalRooms(const CliArgs& a) {
  const double res = a.getDouble("--resolution", 0.05, 0.001, 10.0);
  const world_model::RoomSegmentationOptions rooms = loadParams(a.get("--params"), a.all("--set")).world_model.rooms;
  if (a.has("--dataset")) {
    // Every NAME.png with a NAME_gt_segmentation.png: plain and furnished.
    std::printf("%-22s %-10s %9s %9s %9s %9s %11s\n", "map", "variant", "precision", "recall", "P (area)", "R (area)",
                "rooms/gt");
    const eval::RoomDatasetScores d = eval::scoreRoomDataset(
        a.get("--dataset"), res, rooms, a.has("--png") ? a.get("--png") : "",
        [](const eval::RoomDatasetScores::Row& row) {
          const eval::RoomScores& s = row.scores;
          std::printf("%-22s %-10s %9.3f %9.3f %9.3f %9.3f %5d/%-5d\n", row.name.c_str(), row.variant.c_str(),
                      s.precision, s.recall, s.precision_area, s.recall_area, s.rooms_found, s.rooms_gt);
          std::fflush(stdout);
        });
    if (d.plain_maps)
      std::printf("%-22s %-10s %9.4f %9.4f   (mean of %d maps)\n", "mean", "plain", d.plain_precision, d.plain_recall,
                  d.plain_maps);
    if (d.furnished_maps)
      std::printf("%-22s %-10s %9.4f %9.4f   (mean of %d maps)\n", "mean", "furnished", d.furnished_precision,
                  d.furnished_recall, d.furnished_maps);
    return 0;
  }
  if (a.positional().size() != 1) throw InputError("eval rooms", "expects one MAP.png (or --dataset DIR)");
  const std::string map = a.positional()[0];
  const std::string ext = std::filesystem::path(map).extension().string();
  if (ext != ".png" && ext != ".pgm") return evalRoomsOfWorld(a, map);
  a.require("--gt");
  if (a.has("--png")) prepareOutputFile("--png", a.get("--png"), {".png"});
  if (a.has("--labels")) prepareOutputFile("--labels", a.get("--labels"), {".png"});
  world_model::RoomSegmentation seg;
  const eval::RoomScores s =
      scoreMap(a.positional()[0], a.get("--gt"), res, a.get("--png", ""), a.get("--labels", ""), rooms, &seg);
  std::printf(
      "precision: %.4f\nrecall: %.4f\nprecision_area: %.4f\nrecall_area: %.4f\nrooms: %d\ngt_rooms: %d\n"
      "furniture_islands: %d\n",
      s.precision, s.recall, s.precision_area, s.recall_area, s.rooms_found, s.rooms_gt, seg.furniture_islands);
  if (a.has("--png")) std::printf("wrote %s\n", a.get("--png").c_str());
  if (a.has("--labels")) std::printf("wrote %s\n", a.get("--labels").c_str());
  return 0;
}

}  // namespace

static std::vector<OptionDoc> roomOptions() {
  std::vector<OptionDoc> o{
      {"--gt", "GT.png", "ground truth: rooms as white regions separated by black lines"},
      {"--png", "OUT", "the segmentation as a colour picture (with --dataset: a folder of them)"},
      {"--labels", "OUT.png", "the segmentation as a 16-bit label image (0 = not free, k = room k)"},
      {"--resolution", "M", "metres per pixel (default 0.05, the ipa maps')"},
      {"--dataset", "DIR", "score every map of the folder"}};
  for (auto& p : parameterOptions()) o.push_back(p);  // world_model.rooms, and a world's robot
  return o;
}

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
        &evalSegmentation},
       {CommandSpec{"eval rooms", "[MAP.png]", "room segmentation of a complete occupancy map against its ground truth",
                    "Segments the free space of MAP.png (white free, everything else occupied) into rooms and\n"
                    "scores it as the ipa room-segmentation benchmark does: 'precision:' and 'recall:' (means\n"
                    "over segments and over ground-truth rooms), area-weighted too, and the room counts. With\n"
                    "--dataset DIR: every NAME.png / NAME_furnitures.png with a NAME_gt_segmentation.png in DIR,\n"
                    "a per-map table and the means. MAP may also be a generated world (gen:office?seed=K,\n"
                    "gen:terminal?seed=K): its complete map against its ground-truth rooms, with 'rooms matched:'\n"
                    "(IoU >= 0.7) and 'label accuracy:' (room/corridor by the paper's rule).",
                    0, 1, roomOptions()},
        &evalRooms},
       {CommandSpec{"eval layout", "WORLD", "the incremental room layout after a sweep against the world's rooms",
                    "Maps a generated world along the simulator's oracle sweep with the HybridMapper and\n"
                    "prints 'rooms matched: M/N' (GT rooms whose best map room has IoU >= 0.7 over the map's\n"
                    "free cells), 'label accuracy: A' (room/corridor, the paper's rule), 'id changes: K'\n"
                    "(a fully seen room's id changing over the sweep) and 'frontiers left: F', then the\n"
                    "per-room table and every frontier left. The sweep covers the floor as the frontiers\n"
                    "count it seen: with world_model.frontiers.near_only (the default), within\n"
                    "occupancy.near_range of the LiDAR (--set sim.coverage_range=R for another range).",
                    1, 1, layoutOptions()},
        &evalLayout},
       {CommandSpec{"eval objects", "WORLD", "proposals and the obstacle layer after a sweep against the ground truth",
                    "Maps a world along the simulator's oracle sweep with the HybridMapper and prints\n"
                    "'proposal recall:' (trolleys the LiDAR saw outside the camera's view — at least 150\n"
                    "returns within near_range in one scan — that have a tracked proposal within 0.6 m),\n"
                    "'false proposals:' (tracks on no trolley, also per 200 m2 of explored floor), and the\n"
                    "obstacle layer's 'obstacle precision:' / 'obstacle recall:' of occupied area against\n"
                    "the world's obstacles (rasterised at 5 cm, one cell of tolerance), then per trolley.",
                    1, 1, objectOptions()},
        &evalObjects}},
      ""};
  return group.run(args);
}

}  // namespace trolleybot::apps
