#include "apps/map_commands.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "apps/params.h"
#ifdef TROLLEYBOT_HAS_ROS
#include "apps/ros/bag_map.h"
#endif
#include "common/text.h"
#include "eval/layout_eval.h"
#include "eval/object_eval.h"
#include "eval/segmentation_eval.h"
#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::apps {

namespace {

struct MapSweepStats {
  std::vector<double> total_ms, layout_total_ms;
  std::vector<double> apply_total_ms, wait_ms;  ///< mapper.layout_thread: the scans a worker's layout came in on
  std::vector<double> segmentation_ms, occupancy_ms, objects_ms, obstacles_ms, layout_ms, frontiers_ms, env_points,
      polygons;
  int scans = 0;
  double coverage = 0.0, sim_time = 0.0;
};

/// Drives the oracle sweep of `world` and maps every scan; `on_scan` sees
/// the mapper after each one.
MapSweepStats mapSweep(const Params& p, const hw::sim::World& world, uint64_t seed, double seconds,
                       double coverage_target, world_model::HybridMapper* mapper,
                       const std::function<void(const hw::sim::Simulator&, const world_model::HybridMapper&)>& on_scan,
                       hw::sim::Simulator** sim_out = nullptr) {
  static std::unique_ptr<hw::sim::Simulator> keep;
  keep = std::make_unique<hw::sim::Simulator>(world, p.sim, seed);
  hw::sim::Simulator& sim = *keep;
  if (sim_out) *sim_out = &sim;
  MapSweepStats st;
  double last_stamp = -1.0;
  auto step = [&](const hw::sim::Simulator& s) {
    const hw::sim::SimScan* scan = s.lastScan();
    if (!scan || scan->scan.stamp <= last_stamp) return;
    last_stamp = scan->scan.stamp;
    mapper->update(scan->scan, false);
    const world_model::MapperStageTimes& t = mapper->lastTimes();
    st.total_ms.push_back(t.total_ms);
    st.segmentation_ms.push_back(t.segmentation_ms);
    st.occupancy_ms.push_back(t.occupancy_ms);
    st.objects_ms.push_back(t.objects_ms);
    st.obstacles_ms.push_back(t.obstacles_ms);
    st.env_points.push_back(t.env_points);
    st.polygons.push_back(t.polygons);
    if (t.layout_ran) st.layout_total_ms.push_back(t.total_ms);
    if (t.layout_applied) {
      st.layout_ms.push_back(t.layout_ms);
      st.frontiers_ms.push_back(t.frontiers_ms);
    }
    if (t.layout_applied && !t.layout_ran) {
      st.apply_total_ms.push_back(t.total_ms);
      st.wait_ms.push_back(t.layout_wait_ms);
    }
    ++st.scans;
    if (on_scan) on_scan(s, *mapper);
  };
  step(sim);
  const double period = 1.0 / p.sim.lidar_rate;
  hw::sim::runCoverageSweep(sim, seconds, coverage_target, step, period);
  mapper->updateLayout();
  st.coverage = sim.coverage().fraction();
  st.sim_time = sim.clock().now();
  return st;
}

/// The oracle sweep's coverage target (`--coverage`, default 0.999: the
/// whole floor; at 0.99 the terminal's sweep ended with its halls seen from
/// far only, since the coverage counts what the LiDAR's own rays reach).
double sweepCoverage(const CliArgs& a) { return a.getDouble("--coverage", 0.999, 0.01, 1.0); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

int mapCommand(const CliArgs& a) {
  const Params p = loadParams(a.get("--params"), a.all("--set"));
  const std::string spec = a.positional()[0];
  const std::string out = a.get("-o", "out/map");
  const double every = a.getDouble("--snapshot", 60.0, 1.0, 1e6);
  const uint64_t seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  const hw::sim::World world = hw::sim::loadWorld(spec);
  std::filesystem::create_directories(out);
  world_model::HybridMapper mapper(p.world_model, p.robot);
  double next_snapshot = every;
  int snapshot = 0;
  double next_print = 20.0;
  std::vector<Pose2> sweep_trajectory;
  const MapSweepStats st = mapSweep(
      p, world, seed, a.getDouble("--seconds", 900.0, 1.0, 1e6), sweepCoverage(a), &mapper,
      [&](const hw::sim::Simulator& sim, const world_model::HybridMapper& m) {
        const double t = sim.clock().now();
        if (t >= next_snapshot) {
          char name[64];
          std::snprintf(name, sizeof name, "/snapshot_%03d.png", ++snapshot);
          char title[160];
          std::snprintf(title, sizeof title, "hybrid map at t = %.0f s: %zu rooms, %zu frontiers, %zu proposals", t,
                        m.map().rooms.size(), m.map().frontiers.size(), m.map().proposals.size());
          eval::writeHybridMapPng(m.map(), world, title, out + name, &sim.trajectory(), &p.robot.base);
          next_snapshot += every;
        }
        sweep_trajectory = sim.trajectory();
        if (!a.flag("--quiet") && t >= next_print) {
          std::printf("  t = %6.0f s   coverage %5.1f %%   scans %d   rooms %zu   frontiers %zu   proposals %zu\n", t,
                      100.0 * sim.coverage().fraction(), m.map().scans, m.map().rooms.size(), m.map().frontiers.size(),
                      m.map().proposals.size());
          std::fflush(stdout);
          next_print += 20.0;
        }
      });
  const world_model::HybridMap& map = mapper.map();
  eval::writeHybridMapPng(map, world, "the hybrid map after the sweep", out + "/map.png");
  if (a.has("--zoom")) {
    const Pose2 z = a.getPose("--zoom");  // x, y, size
    const Vec2 c(z.x, z.y);
    eval::writeHybridMapPng(map, world, "the hybrid map after the sweep (zoomed)", out + "/map_zoom.png",
                            &sweep_trajectory, &p.robot.base, &c, z.yaw);
  }
  mapper.save(out + "/map");
  std::printf("scans: %d\ncoverage: %.4f\nrooms: %zu\nfrontiers: %zu\nproposals: %zu\n", st.scans, st.coverage,
              map.rooms.size(), map.frontiers.size(), map.proposals.size());
  std::printf("update_ms: median %.2f, p95 %.2f; with the layout: median %.2f, p95 %.2f (%zu scans)\n",
              eval::median(st.total_ms), percentile(st.total_ms, 0.95), eval::median(st.layout_total_ms),
              percentile(st.layout_total_ms, 0.95), st.layout_total_ms.size());
  if (!st.apply_total_ms.empty())
    std::printf(
        "layout on the worker (mapper.layout_thread): the scans it came in on: median %.2f, p95 %.2f (%zu scans), "
        "waiting for it median %.2f, p95 %.2f\n",
        eval::median(st.apply_total_ms), percentile(st.apply_total_ms, 0.95), st.apply_total_ms.size(),
        eval::median(st.wait_ms), percentile(st.wait_ms, 0.95));
  std::printf(
      "stage medians (ms): segmentation %.2f, occupancy %.2f, objects %.2f, obstacle layer %.2f (p95 %.2f); "
      "layout updates: layout %.2f, frontiers %.2f; P_env points median %.0f, polygons median %.0f\n",
      eval::median(st.segmentation_ms), eval::median(st.occupancy_ms), eval::median(st.objects_ms),
      eval::median(st.obstacles_ms), percentile(st.obstacles_ms, 0.95), eval::median(st.layout_ms),
      eval::median(st.frontiers_ms), eval::median(st.env_points), eval::median(st.polygons));
  std::printf("wrote %s/map.png, %d snapshots, the saved map in %s/map\n", out.c_str(), snapshot, out.c_str());
  return 0;
}

}  // namespace

std::vector<OptionDoc> layoutOptions() {
  std::vector<OptionDoc> o{
      {"--sweep", "", "map along the simulator's oracle coverage sweep (the only mode so far)"},
      {"--seed", "K", "simulator seed (default 1)"},
      {"--seconds", "S", "longest sweep in simulated seconds (default 900)"},
      {"--coverage", "C", "the sweep ends at this floor coverage, 0-1 (default 0.999: a full sweep)"},
      {"--png", "FILE.png", "also draw the final map"}};
  for (auto& p : parameterOptions()) o.push_back(p);
  return o;
}

int evalLayout(const CliArgs& a) {
  if (a.positional().empty()) throw InputError("eval layout", "needs a WORLD");
  Params p = loadParams(a.get("--params"), a.all("--set"));
  // A full sweep is one that sees all the floor as the frontiers count it
  // seen: with frontiers.near_only, within occupancy.near_range (unless
  // sim.coverage_range is set).
  if (p.world_model.frontiers.near_only && p.sim.coverage_range <= 0.0)
    p.sim.coverage_range = p.world_model.occupancy.near_range;
  const std::string spec = a.positional()[0];
  const hw::sim::World world = hw::sim::loadWorld(spec);
  if (world.rooms.empty()) throw InputError(spec, "the world has no ground-truth rooms (the generators' worlds do)");
  if (a.has("--png")) prepareOutputFile("--png", a.get("--png"), {".png"});
  world_model::HybridMapper mapper(p.world_model, p.robot);
  eval::RoomIdMonitor monitor;
  int last_layout = -1;
  const MapSweepStats st = mapSweep(p, world, static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30)),
                                    a.getDouble("--seconds", 900.0, 1.0, 1e6), sweepCoverage(a), &mapper,
                                    [&](const hw::sim::Simulator&, const world_model::HybridMapper& m) {
                                      if (m.map().layout_updates == last_layout) return;
                                      last_layout = m.map().layout_updates;
                                      monitor.observe(m.map(), world);
                                    });
  monitor.observe(mapper.map(), world);
  const eval::LayoutScore s = eval::scoreLayout(mapper.map(), world);
  std::printf("rooms matched: %d/%d\nlabel accuracy: %.4f\nid changes: %d\nfrontiers left: %zu\n", s.matched, s.rooms,
              s.label_accuracy, monitor.changes(), mapper.map().frontiers.size());
  std::printf("coverage: %.4f (floor within %s of the LiDAR)\nscans: %d\nmap rooms: %zu\n", st.coverage,
              p.sim.coverage_range > 0.0 ? (fixed(p.sim.coverage_range, 1) + " m").c_str() : "the reach", st.scans,
              mapper.map().rooms.size());
  std::printf("%-6s %-9s %8s %7s %6s %-9s %s\n", "gt", "kind", "cells", "map_id", "iou", "map_kind", "complete");
  for (const eval::LayoutRoomRow& r : s.rows)
    std::printf("%-6d %-9s %8d %7d %6.3f %-9s %s\n", r.gt, r.gt_corridor ? "corridor" : "room", r.gt_cells, r.map_id,
                r.iou, r.map_id ? (r.map_corridor ? "corridor" : "room") : "-", r.complete ? "yes" : "no");
  for (const world_model::Frontier& f : mapper.map().frontiers)
    std::printf("frontier at (%.2f, %.2f) m, %.2f m long, room %d\n", f.target.x(), f.target.y(), f.length(), f.room);
  if (a.has("--png")) {
    eval::writeHybridMapPng(mapper.map(), world, "the hybrid map after the sweep", a.get("--png"));
    std::printf("wrote %s\n", a.get("--png").c_str());
  }
  return 0;
}

std::vector<OptionDoc> objectOptions() {
  std::vector<OptionDoc> o = layoutOptions();  // the same sweep options
  for (OptionDoc& d : o)
    if (d.name == "--png") d.doc = "also draw the final map with the obstacle layer and the true obstacles";
  return o;
}

int evalObjects(const CliArgs& a) {
  if (a.positional().empty()) throw InputError("eval objects", "needs a WORLD");
  const Params p = loadParams(a.get("--params"), a.all("--set"));
  const std::string spec = a.positional()[0];
  const hw::sim::World world = hw::sim::loadWorld(spec);
  if (a.has("--png")) prepareOutputFile("--png", a.get("--png"), {".png"});
  world_model::HybridMapper mapper(p.world_model, p.robot);
  eval::ObjectEvalOptions eo;
  eo.near_range = p.world_model.occupancy.near_range;
  eo.band_low = p.world_model.occupancy.band_low;
  eo.band_high = p.world_model.occupancy.band_high;
  eval::ObjectVisibilityMonitor monitor(world, p.robot, eo);
  std::vector<double> obstacle_ms;
  std::vector<Pose2> trolleys;
  const MapSweepStats st = mapSweep(p, world, static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30)),
                                    a.getDouble("--seconds", 900.0, 1.0, 1e6), sweepCoverage(a), &mapper,
                                    [&](const hw::sim::Simulator& sim, const world_model::HybridMapper& m) {
                                      trolleys.clear();
                                      for (const auto& t : sim.trolleys()) trolleys.push_back(t.pose);
                                      monitor.observe(*sim.lastScan(), sim.pose(), trolleys);
                                      obstacle_ms.push_back(m.lastTimes().obstacles_ms);
                                    });
  const eval::ObjectScore s = eval::scoreObjects(mapper.map(), monitor, trolleys);
  std::printf("proposal recall: %.4f (%d/%d trolleys seen by the LiDAR outside the camera's view)\n", s.proposal_recall,
              s.trolleys_proposed, s.trolleys_counted);
  std::printf("false proposals: %d (%.2f per 200 m2 of %.0f m2 explored)\n", s.false_proposals, s.false_per_200m2,
              s.explored_m2);
  std::printf("obstacle precision: %.4f (%.2f of %.2f m2 of the layer on a true obstacle)\n", s.obstacle_precision,
              s.layer_on_truth_m2, s.layer_m2);
  std::printf("obstacle recall: %.4f (%.2f of %.2f m2 of %d/%d obstacles seen)\n", s.obstacle_recall,
              s.truth_covered_m2, s.truth_m2, s.obstacles_counted, s.obstacles_total);
  std::printf("layer polygons: %d\ncoverage: %.4f\nscans: %d\n", s.layer_polygons, st.coverage, st.scans);
  if (std::getenv("TROLLEYBOT_TRACE"))
    for (const std::string& line : s.false_obstacles) std::printf("trace: %s\n", line.c_str());
  std::printf("obstacle layer ms: median %.3f, p95 %.3f\n", eval::median(obstacle_ms), percentile(obstacle_ms, 0.95));
  std::printf("%-8s %8s %8s %10s %8s %9s %8s\n", "trolley", "x", "y", "points", "outside", "proposal", "dist");
  for (const eval::TrolleyProposalRow& r : s.rows)
    std::printf("%-8d %8.2f %8.2f %10d %8d %9d %8.2f%s\n", r.trolley, r.centre.x(), r.centre.y(), r.best_points,
                r.best_points_outside, r.proposal, r.distance, r.counted ? "" : "   (not counted)");
  if (a.has("--png")) {
    std::vector<Polygon2> truth;
    for (int k : monitor.obstacles()) truth.push_back(world.solids[k].footprint());
    eval::writeHybridMapPng(mapper.map(), world, "the hybrid map after the sweep: obstacle layer", a.get("--png"),
                            nullptr, nullptr, nullptr, 0.0, nullptr, &truth);
    std::printf("wrote %s\n", a.get("--png").c_str());
  }
  return 0;
}

int runMapCommand(const std::vector<std::string>& args) {
  std::vector<OptionDoc> options{
      {"--sweep", "", "drive the simulator's oracle coverage sweep (the default without --bag)"},
      {"--bag", "FILE.bag", "map a recorded bag instead of a WORLD (a build with ROS)"},
      {"--cloud-topic", "T", "the bag's PointCloud2 topic (default /ouster/points)"},
      {"--odom-topic", "T", "the bag's nav_msgs/Odometry topic (default /Odometry)"},
      {"-o", "DIR", "output directory (default out/map)"},
      {"--snapshot", "S", "a picture every S simulated seconds (default 60)"},
      {"--seed", "K", "simulator seed (default 1)"},
      {"--seconds", "S", "longest sweep in simulated seconds (default 900)"},
      {"--coverage", "C", "the sweep ends at this floor coverage, 0-1 (default 0.999: a full sweep)"},
      {"--zoom", "x,y,size", "also DIR/map_zoom.png: the size x size m square around (x, y), with the trajectory"},
      {"--quiet", "", "no progress lines"}};
  for (auto& o : parameterOptions()) options.push_back(o);
  static const CommandSpec spec{
      "map",
      "WORLD | --bag FILE.bag",
      "build the hybrid map along the oracle sweep and draw every layer",
      std::string("Drives the simulated robot along its ground-truth coverage sweep and maps every scan with\n"
                  "the HybridMapper (segmentation, 2D occupancy, objects, room layout, frontiers). Writes\n"
                  "DIR/snapshot_NNN.png every --snapshot seconds and DIR/map.png at the end (rooms tinted by\n"
                  "id, corridors yellow, ids at their centroids, '?' while not complete; frontiers red;\n"
                  "proposals by state), and the saved map in DIR/map/. Prints the counts and the update\n"
                  "times. With --bag FILE.bag it maps a recorded bag instead (the clouds through the ROS\n"
                  "bridge's ingest, with the bag's odometry): the same map.png and map/, no ground truth.\n\n") +
          kWorldForms,
      0,
      1,
      options};
  if (printHelpIfAsked(spec, args)) return 0;
  const CliArgs a(spec, args);
  if (a.has("--bag")) {
    if (!a.positional().empty()) throw InputError("map", "give a WORLD or --bag FILE.bag, not both");
#ifdef TROLLEYBOT_HAS_ROS
    return mapFromBag(a);
#else
    throw InputError("--bag",
                     "this trolleybot was built without ROS (TROLLEYBOT_ROS=OFF, or the ROS 1 packages were "
                     "missing at configure time): rebuild with them to read bags (scripts/setup installs them)");
#endif
  }
  if (a.positional().empty()) throw InputError("map", "needs a WORLD (or --bag FILE.bag)");
  return mapCommand(a);
}

}  // namespace trolleybot::apps
