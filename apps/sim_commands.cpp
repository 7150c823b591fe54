#include "apps/sim_commands.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "apps/cli_args.h"
#include "apps/params.h"
#include "common/text.h"
#include "eval/segmentation_eval.h"
#include "hw/sim/render.h"
#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/object_proposals.h"
#include "world_model/occupancy_layers.h"
#include "world_model/occupancy_map.h"

namespace trolleybot::apps {

using eval::median;
using eval::writeSegmentationPng;

namespace {

/// Every command that reads parameters validates all of them (and every
/// --set key), whether or not it uses them.
Params paramsFrom(const CliArgs& a) { return loadParams(a.get("--params"), a.all("--set")); }

uint64_t seedFrom(const CliArgs& a) { return static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30)); }

std::vector<OptionDoc> withParams(std::vector<OptionDoc> options) {
  for (auto& o : parameterOptions()) options.push_back(o);
  return options;
}

int sweep(const CliArgs& a, const std::string& spec, const std::string& out_dir, double seconds, bool quiet) {
  const Params p = paramsFrom(a);
  const uint64_t seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  hw::sim::World world = hw::sim::loadWorld(spec);
  std::filesystem::create_directories(out_dir);
  hw::sim::Simulator sim(world, p.sim, seed);
  std::printf("world %s: %.0f m x %.0f m, %s, %s, reachable floor %.0f m², start (%.2f, %.2f) m, yaw %.0f deg\n",
              spec.c_str(), (world.bounds_max - world.bounds_min).x(), (world.bounds_max - world.bounds_min).y(),
              countOf(static_cast<long long>(world.solids.size()), "solid").c_str(),
              countOf(static_cast<long long>(world.trolleys.size()), "trolley").c_str(), sim.coverage().reachableArea(),
              world.start.x, world.start.y, world.start.yaw * 180.0 / M_PI);
  {
    hw::sim::WorldRenderer r(sim.world());
    r.drawWorld();
    r.save(out_dir + "/world.png");
    hw::sim::WorldRenderer s(sim.world());
    s.zoomTo(sim.pose().position(), 2.4 * p.sim.lidar.max_range);
    s.drawWorld();
    s.drawScan(*sim.lastScan());
    s.drawRobot(sim.pose(), p.robot.base);
    s.drawTitle("the first " + std::to_string(p.sim.lidar.rows) + " x " + std::to_string(p.sim.lidar.cols) +
                " scan around the robot, points coloured by ground-truth class");
    s.save(out_dir + "/scan.png");
    hw::sim::writeScanPcd(*sim.lastScan(), out_dir + "/scan.pcd");
  }
  // The hybrid map's first stages along the way: one scan a second segmented
  // (walls vs non-architectural parts), clustered into object proposals and
  // inserted into the occupancy map.
  const world_model::CloudSegmenter segmenter(p.world_model.segmentation);
  const world_model::ObjectProposalExtractor extractor(p.world_model.proposals);
  world_model::OccupancyMap occupancy(p.world_model.occupancy);
  world_model::OccupancyLayers layers(p.world_model.occupancy);  // the 2D fast path, compared with OctoMap's M_o
  std::vector<double> seg_ms, obj_ms, occ_ms, layer_ms;
  std::vector<Vec2> wall_points, proposal_at_trolley, proposal_elsewhere;
  std::set<size_t> trolleys_proposed;
  double next_print = sim.clock().now() + 20.0;
  auto progress = [&](const hw::sim::Simulator& s) {
    const Scan& scan = s.lastScan()->scan;
    const world_model::SegmentedScan seg = segmenter.segment(scan);
    const world_model::ObjectExtraction objects = extractor.extract(scan, seg);
    const auto t_occ = std::chrono::steady_clock::now();
    occupancy.insert(scan, seg);
    occupancy.project();
    occ_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_occ).count());
    const auto t_layers = std::chrono::steady_clock::now();
    layers.insert(scan, seg);
    layer_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_layers).count());
    seg_ms.push_back(seg.timings.total_ms);
    obj_ms.push_back(objects.ms);
    const world_model::ScanToMap to_map(scan);
    for (size_t k = 0; k < seg.walls.size(); k += 8) wall_points.push_back(to_map(scan.points[seg.walls[k]]).head<2>());
    for (const auto& o : objects.proposals) {
      const Vec2 c = o.shape.centroid.head<2>();
      bool at_trolley = false;
      for (size_t t = 0; t < s.trolleys().size(); ++t)
        if ((s.trolleys()[t].pose.position() - c).norm() < 0.5) {
          at_trolley = true;
          trolleys_proposed.insert(t);
        }
      (at_trolley ? proposal_at_trolley : proposal_elsewhere).push_back(c);
    }
    if (seg_ms.size() == 10)
      writeSegmentationPng(s, seg, "one segmented scan (the 10th)", out_dir + "/segmentation.png");
    if (!quiet && s.clock().now() >= next_print) {
      std::printf("  t = %6.0f s   coverage %5.1f %%   control steps %zu   collisions %zu   proposals %zu\n",
                  s.clock().now(), 100.0 * s.coverage().fraction(), s.trajectory().size(), s.collisions().size(),
                  proposal_at_trolley.size() + proposal_elsewhere.size());
      next_print += 20.0;
    }
    std::fflush(stdout);
  };
  const hw::sim::SweepResult r = hw::sim::runCoverageSweep(sim, seconds, 0.99, progress, 1.0);
  {
    hw::sim::WorldRenderer h(sim.world());
    h.drawWorld();
    h.drawPoints(wall_points, {230, 120, 30}, 1, "P_walls (every 8th point of every scan)");
    h.drawTrolleys(sim.trolleys());
    h.drawPoints(proposal_elsewhere, {0, 0, 220}, 4, "proposal not at a trolley");
    h.drawPoints(proposal_at_trolley, {0, 160, 0}, 4, "proposal at a trolley");
    h.drawTitle("the hybrid map's walls and object proposals after the sweep");
    h.save(out_dir + "/hybrid_map.png");
  }
  const world_model::OccupancyGrid2D& grid = occupancy.project();
  const std::vector<world_model::FrontierCluster> frontiers = world_model::findFrontiers(grid);
  {
    hw::sim::WorldRenderer o(sim.world());
    o.drawWorld();
    std::vector<Vec2> free_cells, occupied_cells, frontier_cells;
    for (int iy = 0; iy < grid.height; ++iy)
      for (int ix = 0; ix < grid.width; ++ix) {
        const world_model::Cell c = grid.cells[static_cast<size_t>(iy) * grid.width + ix];
        if (c == world_model::Cell::kFree) free_cells.push_back(grid.center(ix, iy));
        if (c == world_model::Cell::kOccupied) occupied_cells.push_back(grid.center(ix, iy));
      }
    for (const auto& f : frontiers) frontier_cells.insert(frontier_cells.end(), f.cells.begin(), f.cells.end());
    o.drawPoints(free_cells, {200, 235, 200}, 1, "M_o free");
    o.drawPoints(occupied_cells, {40, 40, 40}, 1, "M_o occupied");
    o.drawPoints(frontier_cells, {0, 0, 230}, 2, "frontier");
    o.drawTitle("the occupancy map M_o and its frontiers after the sweep");
    o.save(out_dir + "/occupancy.png");
  }
  double length = 0.0;
  for (size_t i = 1; i < sim.trajectory().size(); ++i)
    length += (sim.trajectory()[i].position() - sim.trajectory()[i - 1].position()).norm();
  hw::sim::WorldRenderer m(sim.world());
  m.drawWorld();
  m.drawCoverage(sim.coverage());
  m.drawTrajectory(sim.trajectory());
  m.drawRobot(sim.pose(), p.robot.base);
  m.drawTitle("oracle sweep: the floor the LiDAR saw and the trajectory");
  m.save(out_dir + "/sweep.png");
  hw::sim::writeCoveragePlot({{"oracle sweep (knows the map)", sim.coverage().series()}},
                             "ground-truth coverage of reachable floor", out_dir + "/coverage.png");
  const size_t proposals = proposal_at_trolley.size() + proposal_elsewhere.size();
  // The 2D layers against OctoMap's M_o over the cells both call known.
  int64_t known_both = 0;
  const double agreement = agreementOnKnown(grid, layers.band(), &known_both);
  std::ofstream report(out_dir + "/report.md");
  report
      << "# trolleybot simulator demo\n\n"
      << "- world: `" << spec << "`\n"
      << "- reachable floor: " << fixed(sim.coverage().reachableArea(), 0) << " m²\n"
      << "- coverage: " << fixed(100.0 * r.coverage, 1) << " % after " << fixed(r.time, 0) << " s simulated\n"
      << "- path length: " << fixed(length, 0) << " m, " << countOf(r.goals, "goal") << ", "
      << countOf(r.collisions, "collision") << "\n"
      << "- hybrid map, one scan a second: " << countOf(static_cast<long long>(seg_ms.size()), "scan") << ", median "
      << fixed(median(seg_ms), 2) << " ms segmentation + " << fixed(median(obj_ms), 2) << " ms object proposals; "
      << countOf(static_cast<long long>(proposals), "proposal") << ", " << proposal_at_trolley.size()
      << " of them at a trolley; " << trolleys_proposed.size() << " of "
      << countOf(static_cast<long long>(sim.trolleys().size()), "trolley")
      << " proposed at least once; occupancy (OctoMap + M_o) median " << fixed(median(occ_ms), 1) << " ms a scan, "
      << grid.count(world_model::Cell::kFree) << " free cells, "
      << countOf(static_cast<long long>(frontiers.size()), "frontier cluster") << " left\n"
      << "- 2D occupancy layers (from each scan directly): median " << fixed(median(layer_ms), 2)
      << " ms a scan; agree with the OctoMap M_o on " << fixed(100.0 * agreement, 2) << " % of the " << known_both
      << " cells both call known\n"
      << "- pictures: world.png, scan.png, segmentation.png, hybrid_map.png, occupancy.png, sweep.png, coverage.png; "
         "scan.pcd\n";
  std::printf("coverage %.1f %% after %.0f s simulated, %.0f m driven, %s, %s\n", 100.0 * r.coverage, r.time, length,
              countOf(r.goals, "goal").c_str(), countOf(r.collisions, "collision").c_str());
  std::printf("hybrid map: %zu scans, median %.2f ms segmentation + %.2f ms objects; %zu of %zu trolleys proposed\n",
              seg_ms.size(), median(seg_ms), median(obj_ms), trolleys_proposed.size(), sim.trolleys().size());
  std::printf(
      "wrote %s/{world.png, scan.png, scan.pcd, segmentation.png, hybrid_map.png, occupancy.png, sweep.png, "
      "coverage.png, report.md}\n",
      out_dir.c_str());
  return 0;
}

int simRender(const CliArgs& a) {
  paramsFrom(a);
  const std::string out = a.require("-o");
  prepareOutputFile("-o", out, {".png"});
  const hw::sim::World world = hw::sim::loadWorld(a.positional()[0]);
  hw::sim::WorldRenderer r(world);
  r.drawWorld();
  if (a.flag("--rooms")) {
    if (world.rooms.empty()) throw InputError("--rooms", "the world '" + world.source + "' has no ground-truth rooms");
    for (const auto& room : world.rooms) {
      const bool corridor = room.kind == hw::sim::GroundTruthRoom::Kind::kCorridor;
      r.drawOutline(room.polygon, corridor ? std::array<uint8_t, 3>{0, 140, 255} : std::array<uint8_t, 3>{200, 0, 160},
                    3, corridor ? "ground-truth corridor" : "ground-truth room");
    }
  }
  r.save(out);
  std::printf("wrote %s (%d x %d px): %s, %s%s\n", out.c_str(), r.width(), r.height(),
              countOf(static_cast<long long>(world.solids.size()), "solid").c_str(),
              countOf(static_cast<long long>(world.trolleys.size()), "trolley").c_str(),
              world.rooms.empty()
                  ? ""
                  : (", " + countOf(static_cast<long long>(world.rooms.size()), "ground-truth room")).c_str());
  return 0;
}

int simScan(const CliArgs& a) {
  const std::string out = a.require("-o");
  prepareOutputFile("-o", out, {".pcd"});
  if (a.has("--png")) prepareOutputFile("--png", a.get("--png"), {".png"});
  a.require("--pose");
  const Pose2 pose = a.getPose("--pose");
  const Params p = paramsFrom(a);
  hw::sim::World world = hw::sim::loadWorld(a.positional()[0]);
  const std::string problem = hw::sim::poseProblem(world, pose, p.robot.base);
  if (!problem.empty()) throw InputError("--pose", problem);
  world.start = pose;
  hw::sim::Simulator sim(world, p.sim, seedFrom(a));
  hw::sim::writeScanPcd(*sim.lastScan(), out);
  int valid = 0;
  for (float r : sim.lastScan()->scan.range) valid += r > 0.0f;
  std::printf("wrote %s: %d x %d points, %d returns\n", out.c_str(), sim.lastScan()->scan.rows,
              sim.lastScan()->scan.cols, valid);
  if (a.has("--png")) {
    hw::sim::WorldRenderer r(sim.world());
    if (a.has("--zoom")) r.zoomTo(pose.position(), a.getDouble("--zoom", 12.0, 1.0, 1000.0));
    r.drawWorld();
    r.drawScan(*sim.lastScan());
    r.drawRobot(pose, p.robot.base);
    r.drawTitle("one " + std::to_string(p.sim.lidar.rows) + " x " + std::to_string(p.sim.lidar.cols) +
                " scan, points coloured by ground-truth class");
    r.save(a.get("--png"));
    std::printf("wrote %s\n", a.get("--png").c_str());
  }
  return 0;
}

int simExport(const CliArgs& a) {
  paramsFrom(a);
  const std::string out = a.require("-o");
  prepareOutputFile("-o", out, {".yaml", ".yml"});
  const hw::sim::World world = hw::sim::loadWorld(a.positional()[0]);
  hw::sim::saveWorldYaml(world, out);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

int simSweep(const CliArgs& a) {
  return sweep(a, a.positional()[0], a.get("--out", "out/sweep"), a.getDouble("--seconds", 600.0, 1.0, 1e6),
               a.flag("--quiet"));
}

const char* const kSweepWrites =
    "Writes to DIR: world.png, scan.png, scan.pcd (the first scan), segmentation.png, hybrid_map.png,\n"
    "occupancy.png, sweep.png (trajectory), coverage.png (coverage against time) and report.md.";

}  // namespace

int runSimCommand(const std::vector<std::string>& args) {
  static const CommandGroup group{
      "sim",
      "The built-in deterministic simulator.",
      {{CommandSpec{
            "sim render", "WORLD", "a top-down picture of the world",
            "Draws walls, obstacles, pillars, trolleys, the dock, the start pose and ceiling regions,\n"
            "with a scale bar in metres and a key; writes FILE.png and prints its size.",
            1, 1,
            withParams({{"-o", "FILE.png", "the picture to write (required)"},
                        {"--rooms", "", "also outline the ground-truth rooms and corridors (generated worlds)"}})},
        &simRender},
       {CommandSpec{"sim scan", "WORLD", "one LiDAR scan at a pose",
                    "Simulates one scan from the pose and writes it as an organized binary PCD (fields x y z\n"
                    "label, sensor frame); --png also draws it over the world.",
                    1, 1,
                    withParams({{"--pose", "x,y,yaw", "the robot's pose in the world [m, m, rad] (required)"},
                                {"-o", "FILE.pcd", "the scan to write (required)"},
                                {"--png", "FILE.png", "also draw the scan"},
                                {"--zoom", "M", "with --png: draw only M metres around the robot"},
                                {"--seed", "K", "simulator noise seed (default 1)"}})},
        &simScan},
       {CommandSpec{"sim export", "WORLD", "write the world in the YAML world format",
                    "Writes FILE.yaml; doubles are written so that they read back exactly, so simulating\n"
                    "the exported file gives the same world.",
                    1, 1, withParams({{"-o", "FILE.yaml", "the world file to write (required)"}})},
        &simExport},
       {CommandSpec{"sim sweep", "WORLD", "an oracle coverage sweep on ground truth",
                    std::string("Drives the robot along a coverage route planned on the ground truth, running the\n"
                                "hybrid map's stages on one scan a second. ") +
                        kSweepWrites,
                    1, 1,
                    withParams({{"--out", "DIR", "output folder (default out/sweep)"},
                                {"--seconds", "S", "simulated time limit (default 600)"},
                                {"--seed", "K", "simulator noise seed (default 1)"},
                                {"--quiet", "", "no progress lines"}})},
        &simSweep}},
      kWorldForms};
  return group.run(args);
}

const CommandSpec& demoSpec() {
  static const CommandSpec spec{"demo",
                                "",
                                "the main job: the simulator demo with its report",
                                std::string("Runs the oracle sweep of `trolleybot sim sweep` on WORLD (default\n"
                                            "gen:office?seed=1&trolleys=4). ") +
                                    kSweepWrites,
                                0,
                                0,
                                withParams({{"--world", "WORLD", "the world (default gen:office?seed=1&trolleys=4)"},
                                            {"--out", "DIR", "output folder (default out/demo)"},
                                            {"--seconds", "S", "simulated time limit (default 600)"},
                                            {"--seed", "K", "simulator noise seed (default 1)"},
                                            {"--quiet", "", "no progress lines"}})};
  return spec;
}

int runDemo(const std::vector<std::string>& args) {
  if (printHelpIfAsked(demoSpec(), args)) return 0;
  const CliArgs a(demoSpec(), args);
  const std::string world = a.get("--world", "gen:office?seed=1&trolleys=4");
  const std::string out = a.get("--out", "out/demo");
  std::printf("trolleybot demo: oracle sweep of %s with the hybrid map's first stages\n", world.c_str());
  return sweep(a, world, out, a.getDouble("--seconds", 600.0, 1.0, 1e6), a.flag("--quiet"));
}

}  // namespace trolleybot::apps
