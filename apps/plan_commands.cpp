#include "apps/plan_commands.h"

#include <chrono>
#include <cstdio>
#include <limits>
#include <optional>

#include "apps/cli_args.h"
#include "apps/params.h"
#include "common/text.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/render.h"
#include "hw/sim/world_io.h"
#include "skills/navigator.h"
#include "skills/planning/hybrid_astar.h"
#include "skills/planning/sampling_planner.h"
#include "skills/planning/topological_graph.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::apps {

namespace {

int plan(const CliArgs& a) {
  const Params p = loadParams(a.get("--params"), a.all("--set"));
  a.require("--from");
  a.require("--to");
  const Pose2 from = a.getPose("--from"), to = a.getPose("--to");
  const std::string planner = a.get("--planner", "hybrid_astar");
  if (planner != "hybrid_astar" && planner != "topological" && planner != "rrtstar" && planner != "bitstar")
    throw InputError("--planner",
                     "'" + planner + "' is not available; expected hybrid_astar, topological, rrtstar or bitstar");
  const double seconds = a.getDouble("--seconds", 1.0, 0.01, 600.0);
  if (a.has("-o")) prepareOutputFile("-o", a.get("-o"), {".png"});
  const hw::sim::World world = hw::sim::loadWorld(a.positional()[0]);
  skills::HybridAStarOptions o = p.skills.planning;  // --margin, --no-reverse, --weight override skills.planning
  o.clearance_margin = a.getDouble("--margin", o.clearance_margin, 0.0, 2.0);
  if (a.flag("--no-reverse")) o.allow_reverse = false;
  o.heuristic_weight = a.getDouble("--weight", o.heuristic_weight, 1.0, 10.0);
  // On the world's ground truth, or on what a mission saw: its saved hybrid
  // map, planned on as the mission's navigator plans (its band layer, the
  // narrower margins it falls back to, a start it stands too near
  // something to leave): why did it find no path there?
  const bool on_map = a.has("--map");
  if (on_map && planner != "hybrid_astar")
    throw InputError("--map", "plans with the mission's navigator (Hybrid A*) only");
  std::optional<world_model::HybridMapper> mapper;
  if (on_map) mapper.emplace(world_model::HybridMapper::load(a.get("--map"), p.world_model, p.robot));
  const OccupancyGrid2D grid = on_map ? mapper->map().band : hw::sim::blockingGrid(world, p.robot.base, 0.05);
  const bool holding = a.flag("--holding");
  const skills::VehicleGeometry geometry = skills::vehicleGeometryOf(p.robot, holding);
  const skills::HybridAStar astar(grid, geometry, o);
  const auto t0 = std::chrono::steady_clock::now();
  skills::SegmentedPlan segmented;
  if (on_map) {
    skills::SkillsOptions so = p.skills;
    so.planning = o;
    skills::Navigator navigator(p.robot, so);
    skills::NavigationGoal goal;
    goal.pose = to;
    goal.holding = holding;
    skills::PlanResult& r = segmented.plan;
    if (navigator.start(mapper->map(), from, goal, 0.0)) {
      r.status = skills::PlanResult::Status::kFound;
      r.path = navigator.path();
      for (size_t i = 1; i < r.path.size(); ++i)
        r.length += (r.path[i].pose.position() - r.path[i - 1].pose.position()).norm();
      r.min_clearance = std::numeric_limits<double>::infinity();
      for (const auto& q : r.path) r.min_clearance = std::min(r.min_clearance, astar.bodyClearance(q.pose));
    } else {
      r.status = navigator.lastPlanStatus();
      r.reason = navigator.reason();
    }
    r.expansions = navigator.lastPlanExpansions();
  } else if (planner == "topological") {
    // The graph over the world's obstacles with the footprint's half width
    // plus the margin as its clearance; Hybrid A* along its route.
    skills::TopologicalGraphOptions go;
    go.clearance = p.robot.base.width / 2 + o.clearance_margin;
    const skills::TopologicalGraph graph(hw::sim::blockingPolygons(world, p.robot.base), world.bounds_min,
                                         world.bounds_max, go);
    segmented = skills::planSegmented(astar, graph, from, to);
  } else if (planner == "rrtstar" || planner == "bitstar") {
    skills::SamplingPlannerOptions so;
    so.kind = planner == "rrtstar" ? skills::SamplingPlannerOptions::Kind::kRrtStar
                                   : skills::SamplingPlannerOptions::Kind::kBitStar;
    so.seconds = seconds;
    segmented.plan = skills::planSampling(astar, from, to, so);
  } else {
    segmented.plan = astar.plan(from, to);
  }
  const skills::PlanResult& r = segmented.plan;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("status: %s\n", skills::toString(r.status));
  if (!r.found()) std::printf("reason: %s\n", r.reason.c_str());
  std::printf("length_m: %s\ntime_ms: %s\nmin_clearance_m: %s\nexpansions: %lld\n", fixed(r.length, 2).c_str(),
              fixed(ms, 1).c_str(), fixed(r.found() ? r.min_clearance : 0.0, 3).c_str(),
              static_cast<long long>(r.expansions));
  if (planner == "hybrid_astar") std::printf("smoothed_segments: %d\n", r.smoothed_segments);
  if (planner == "topological")
    std::printf("waypoints: %zu\nsegments: %d\n", segmented.waypoints.size(), segmented.segments);
  if (a.has("-o")) {
    const Polygon2 footprint = geometry.footprint();
    hw::sim::WorldRenderer img(world);
    if (a.has("--zoom")) {
      const Pose2 z = a.getPose("--zoom");  // x, y, size
      if (!(z.yaw > 0.0)) throw InputError("--zoom", "expects x,y,size with size > 0");
      img.zoomTo(z.position(), z.yaw);
    }
    img.drawWorld();
    if (on_map) img.drawGrid(grid);
    std::vector<Pose2> poses;
    for (const auto& q : r.path) poses.push_back(q.pose);
    img.drawTrajectory(poses);
    if (!segmented.waypoints.empty()) img.drawPoints(segmented.waypoints, {200, 120, 0}, 4, "topological waypoints");
    // The footprint about every metre, and at both ends.
    double since = 1e9;
    for (size_t i = 0; i < r.path.size(); ++i) {
      if (i > 0) since += (r.path[i].pose.position() - r.path[i - 1].pose.position()).norm();
      if (since >= 1.0 || i + 1 == r.path.size()) {
        img.drawOutline(transformPolygon(r.path[i].pose, footprint), {0, 0, 200}, 1, "footprint along the path");
        since = 0.0;
      }
    }
    img.drawRobot(from, p.robot.base);
    img.drawOutline(transformPolygon(to, footprint), {0, 160, 0}, 2, "goal");
    img.drawTitle("Hybrid A*: " + std::string(skills::toString(r.status)) + ", " + fixed(r.length, 1) +
                  " m, min clearance " + fixed(r.found() ? r.min_clearance : 0.0, 2) + " m");
    img.save(a.get("-o"));
    std::printf("wrote %s\n", a.get("-o").c_str());
  }
  return r.found() ? 0 : 1;
}

}  // namespace

int runPlanCommand(const std::vector<std::string>& args) {
  std::vector<OptionDoc> options{
      {"--from", "x,y,yaw", "start pose of the rear axle [m, m, rad] (required)"},
      {"--to", "x,y,yaw", "goal pose (required)"},
      {"--planner", "NAME",
       "hybrid_astar (default: one search) or topological (the graph's route, then Hybrid A* leg by leg; "
       "time_ms includes building the graph), rrtstar or bitstar (OMPL, with the same clearance check, "
       "for comparison: wall-clock bounded, so not reproducible)"},
      {"--seconds", "S", "the OMPL planners' budget (default 1)"},
      {"--margin", "M",
       "clearance kept between the footprint and obstacles (default skills.planning.clearance_margin)"},
      {"--no-reverse", "", "forward driving only (Dubins shots)"},
      {"--weight", "W",
       "heuristic weight of the search (default skills.planning.heuristic_weight, 1: shortest under its costs)"},
      {"--map", "DIR",
       "plan on a mission's saved hybrid map (DIR is the run's map/ directory) as the mission's navigator plans "
       "(its band layer, the narrower margins it falls back to, a start too near something to leave) instead of "
       "on the world's ground truth; WORLD is still drawn"},
      {"--holding", "", "the footprint with a held trolley ahead of the gripper (as ReturnToDock plans)"},
      {"-o", "FILE.png", "draw the world, the path and the footprint along it"},
      {"--zoom", "x,y,size", "draw only the size x size m square around (x, y)"}};
  for (auto& o : parameterOptions()) options.push_back(o);
  static const CommandSpec spec{
      "plan",
      "WORLD",
      "plan one path on the world's ground-truth obstacles",
      std::string("Prints 'status: found|no_path|budget_exhausted|start_blocked|goal_blocked' (and 'reason:'),\n"
                  "'length_m:', 'time_ms:', 'min_clearance_m:' and 'expansions:'. Exit 0 when a path is\n"
                  "found, 1 when not, 2 for bad input. The robot's geometry is robot.base (with --holding, and the\n"
                  "load of robot.gripper).\n\n") +
          kWorldForms,
      1,
      1,
      options};
  if (printHelpIfAsked(spec, args)) return 0;
  return plan(CliArgs(spec, args));
}

}  // namespace trolleybot::apps
