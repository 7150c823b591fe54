#include "apps/sim_commands.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "apps/cli_args.h"
#include "apps/params.h"
#include "eval/segmentation_eval.h"
#include "hw/sim/render.h"
#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/object_proposals.h"
#include "world_model/occupancy_map.h"

namespace trolleybot::apps {

using eval::median;
using eval::SegmentationCounts;
using eval::SegmentationEvalOptions;
using eval::evaluateSegmentation;
using eval::writeSegmentationPng;

namespace {

const char* kSimHelp =
    "usage: trolleybot sim <command> WORLD [options]\n"
    "\n"
    "The built-in deterministic simulator.\n"
    "\n"
    "commands:\n"
    "  render WORLD -o world.png            top-down picture: walls, obstacles, pillars, trolleys,\n"
    "                                       dock, start, ceiling regions\n"
    "  scan WORLD --pose x,y,yaw -o s.pcd   one LiDAR scan as an organized binary PCD (fields x y z\n"
    "                                       label, sensor frame); --png s.png also draws it\n"
    "  export WORLD -o world.yaml           write the world in the YAML world format\n"
    "  sweep WORLD --out DIR [--seconds S]  oracle coverage sweep on ground truth; writes the\n"
    "                                       trajectory, coverage map and coverage curve as PNG\n"
    "\n"
    "WORLD is one of:\n"
    "  gen:office?seed=K&trolleys=N         20 m x 20 m office (rooms, corridor, furniture, pillars)\n"
    "  gen:terminal?seed=K&trolleys=N       40 m x 100 m terminal (halls, side rooms, check-in islands)\n"
    "  FILE.yaml                            a world file (docs/worlds.md) or a ROS map_server map\n"
    "  FILE.png?resolution=0.05             a floor plan image (black walls, grey furniture)\n"
    "  FILE.sdf                             a Gazebo SDF world of <box> geometry\n"
    "  imports take &ceiling=H&trolleys=N&seed=K&furniture_height=H\n"
    "\n"
    "common options:\n"
    "  --params FILE      parameter file (default: config/params.yaml)\n"
    "  --set KEY=VALUE    override one parameter, e.g. --set sim.lidar.range_noise=0\n"
    "  --seed K           simulator noise seed (default 1)\n";

Params paramsFrom(const CliArgs& a) {
  return loadParams(a.get("--params", defaultParamsPath()), a.all("--set"));
}

std::string requireWorld(const CliArgs& a, size_t index) {
  if (a.positional().size() <= index) throw InputError("trolleybot sim", "missing WORLD (see trolleybot sim --help)");
  return a.positional()[index];
}

std::string requireOut(const CliArgs& a, const std::string& what) {
  if (!a.has("-o")) throw InputError("trolleybot sim", "missing -o " + what);
  return a.get("-o");
}

void ensureParent(const std::string& path) {
  const auto parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

int sweep(const CliArgs& a, const std::string& spec, const std::string& out_dir, double seconds, bool quiet) {
  const Params p = paramsFrom(a);
  const uint64_t seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  hw::sim::World world = hw::sim::loadWorld(spec);
  std::filesystem::create_directories(out_dir);
  hw::sim::Simulator sim(world, p.sim, seed);
  std::printf("world %s: %.0f m x %.0f m, %zu solids, %zu trolleys, reachable floor %.0f m²\n", spec.c_str(),
              (world.bounds_max - world.bounds_min).x(), (world.bounds_max - world.bounds_min).y(),
              world.solids.size(), world.trolleys.size(), sim.coverage().reachableArea());
  {
    hw::sim::WorldRenderer r(sim.world());
    r.drawWorld();
    r.save(out_dir + "/world.png");
    hw::sim::WorldRenderer s(sim.world());
    s.drawWorld();
    s.drawScan(*sim.lastScan());
    s.drawRobot(sim.pose(), p.sim.base);
    s.drawTitle("one 64 x 1024 scan, coloured by ground-truth class");
    s.save(out_dir + "/scan.png");
    hw::sim::writeScanPcd(*sim.lastScan(), out_dir + "/scan.pcd");
  }
  // Hybrid map I along the way: one scan a second segmented (walls vs
  // non-architectural parts) and clustered into object proposals.
  world_model::CloudSegmenterOptions seg_options;
  seg_options.ground_ceiling = p.world_model.ground_ceiling;
  seg_options.wall_separator = p.world_model.wall_separator;
  const world_model::CloudSegmenter segmenter(seg_options);
  const world_model::ObjectProposalExtractor extractor(p.world_model.proposals);
  world_model::OccupancyMap occupancy(p.world_model.occupancy);
  std::vector<double> seg_ms, obj_ms, occ_ms;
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
    if (seg_ms.size() == 10) writeSegmentationPng(s, seg, "one scan: P_walls blue, P_non_arch green, W_contour outlines",
                                                  out_dir + "/segmentation.png");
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
    h.drawPoints(wall_points, {230, 120, 30}, 1);
    h.drawTrolleys(sim.trolleys());
    h.drawPoints(proposal_elsewhere, {0, 0, 220}, 4);
    h.drawPoints(proposal_at_trolley, {0, 160, 0}, 4);
    h.drawTitle("P_walls of all scans; proposals: green at a trolley, red not");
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
    o.drawPoints(free_cells, {200, 235, 200}, 1);
    o.drawPoints(occupied_cells, {40, 40, 40}, 1);
    o.drawPoints(frontier_cells, {0, 0, 230}, 2);
    o.drawTitle("M_o: free green, occupied black, frontiers red");
    o.save(out_dir + "/occupancy.png");
  }
  double length = 0.0;
  for (size_t i = 1; i < sim.trajectory().size(); ++i)
    length += (sim.trajectory()[i].position() - sim.trajectory()[i - 1].position()).norm();
  hw::sim::WorldRenderer m(sim.world());
  m.drawWorld();
  m.drawCoverage(sim.coverage());
  m.drawTrajectory(sim.trajectory());
  m.drawRobot(sim.pose(), p.sim.base);
  m.drawTitle("oracle sweep: seen floor (green) and trajectory (blue)");
  m.save(out_dir + "/sweep.png");
  hw::sim::writeCoveragePlot({{"oracle sweep (knows the map)", sim.coverage().series()}},
                             "ground-truth coverage of reachable floor", out_dir + "/coverage.png");
  std::ofstream report(out_dir + "/report.md");
  report << "# trolleybot simulator demo\n\n"
         << "- world: `" << spec << "`\n"
         << "- reachable floor: " << sim.coverage().reachableArea() << " m²\n"
         << "- coverage: " << 100.0 * r.coverage << " % after " << r.time << " s simulated\n"
         << "- path length: " << length << " m, goals: " << r.goals << ", collisions: " << r.collisions << "\n"
         << "- hybrid map I, one scan a second: " << seg_ms.size() << " scans, median " << median(seg_ms)
         << " ms segmentation + " << median(obj_ms) << " ms object proposals; "
         << proposal_at_trolley.size() + proposal_elsewhere.size() << " proposals, " << proposal_at_trolley.size()
         << " of them at a trolley; " << trolleys_proposed.size() << " of " << sim.trolleys().size()
         << " trolleys proposed at least once; occupancy (OctoMap + M_o) median " << median(occ_ms) << " ms a scan, "
         << grid.count(world_model::Cell::kFree) << " free cells, " << frontiers.size() << " frontier clusters left\n"
         << "- pictures: world.png, scan.png, segmentation.png, hybrid_map.png, occupancy.png, sweep.png, coverage.png; "
            "scan.pcd\n";
  std::printf("coverage %.1f %% after %.0f s simulated, %.0f m driven, %d goals, %d collisions\n", 100.0 * r.coverage,
              r.time, length, r.goals, r.collisions);
  std::printf("hybrid map I: %zu scans, median %.2f ms segmentation + %.2f ms objects; %zu of %zu trolleys proposed\n",
              seg_ms.size(), median(seg_ms), median(obj_ms), trolleys_proposed.size(), sim.trolleys().size());
  std::printf("wrote %s/{world.png, scan.png, scan.pcd, segmentation.png, hybrid_map.png, occupancy.png, sweep.png, "
              "coverage.png, report.md}\n",
              out_dir.c_str());
  return 0;
}

}  // namespace

int runSimCommand(const std::vector<std::string>& args) {
  if (auto code = helpRequested(args, kSimHelp)) return *code;
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  const std::set<std::string> common{"--params", "--set", "--seed"};
  auto with = [&](std::set<std::string> extra) {
    extra.insert(common.begin(), common.end());
    return extra;
  };
  if (cmd == "render") {
    CliArgs a(rest, with({"-o"}), {});
    const std::string out = requireOut(a, "world.png");
    const hw::sim::World world = hw::sim::loadWorld(requireWorld(a, 0));
    hw::sim::WorldRenderer r(world);
    r.drawWorld();
    ensureParent(out);
    r.save(out);
    std::printf("wrote %s (%d x %d px): %zu solids, %zu trolleys\n", out.c_str(), r.width(), r.height(),
                world.solids.size(), world.trolleys.size());
    return 0;
  }
  if (cmd == "scan") {
    CliArgs a(rest, with({"-o", "--pose", "--png"}), {});
    const std::string out = requireOut(a, "scan.pcd");
    if (!a.has("--pose")) throw InputError("trolleybot sim scan", "missing --pose x,y,yaw");
    const Pose2 pose = a.getPose("--pose");
    const Params p = paramsFrom(a);
    hw::sim::World world = hw::sim::loadWorld(requireWorld(a, 0));
    world.start = pose;
    hw::sim::Simulator sim(world, p.sim, static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30)));
    ensureParent(out);
    hw::sim::writeScanPcd(*sim.lastScan(), out);
    int valid = 0;
    for (float r : sim.lastScan()->scan.range) valid += r > 0.0f;
    std::printf("wrote %s: %d x %d points, %d returns\n", out.c_str(), sim.lastScan()->scan.rows,
                sim.lastScan()->scan.cols, valid);
    if (a.has("--png")) {
      hw::sim::WorldRenderer r(sim.world());
      r.drawWorld();
      r.drawScan(*sim.lastScan());
      r.drawRobot(pose, p.sim.base);
      ensureParent(a.get("--png"));
      r.save(a.get("--png"));
      std::printf("wrote %s\n", a.get("--png").c_str());
    }
    return 0;
  }
  if (cmd == "export") {
    CliArgs a(rest, with({"-o"}), {});
    const std::string out = requireOut(a, "world.yaml");
    const hw::sim::World world = hw::sim::loadWorld(requireWorld(a, 0));
    ensureParent(out);
    hw::sim::saveWorldYaml(world, out);
    std::printf("wrote %s\n", out.c_str());
    return 0;
  }
  if (cmd == "sweep") {
    CliArgs a(rest, with({"--out", "--seconds"}), {"--quiet"});
    return sweep(a, requireWorld(a, 0), a.get("--out", "out/sweep"), a.getDouble("--seconds", 600.0, 1.0, 1e6),
                 a.flag("--quiet"));
  }
  throw InputError("trolleybot sim", "unknown command '" + cmd + "' (see trolleybot sim --help)");
}

int runDemo(const std::vector<std::string>& args) {
  CliArgs a(args, {"--world", "--out", "--seconds", "--params", "--set", "--seed"}, {"--quiet"});
  const std::string world = a.get("--world", "gen:office?seed=1&trolleys=4");
  const std::string out = a.get("--out", "out/demo");
  std::printf("trolleybot demo: simulator sweep of %s (the find-and-fetch mission replaces this demo once the\n"
              "mission stack lands; see the issues)\n",
              world.c_str());
  return sweep(a, world, out, a.getDouble("--seconds", 600.0, 1.0, 1e6), a.flag("--quiet"));
}

}  // namespace trolleybot::apps
