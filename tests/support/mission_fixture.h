#pragma once
// The fixture library for skill- and mission-level tests (docs/skills.md):
// a tiny world, the simulated robot in it, the hybrid mapper and every skill
// wired into a MissionContext, and a factory with the mission's BT nodes —
// so that a test of a skill is a few lines:
//
//   MissionFixture f(oneRoom({{6.0, 2.5, 0.0}}));
//   f.look(1.0);                                   // map what the robot sees
//   const auto t = f.select();                     // the next target
//   EXPECT_EQ(t.kind, skills::TargetKind::kProposal);
//   const auto r = f.run(kTreeXml, 300.0);         // or a whole (sub)tree; runFile(path, s) for a file

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bt/factory.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world.h"
#include "nodes/executive.h"
#include "nodes/mission_context.h"
#include "nodes/mission_nodes.h"

namespace trolleybot::testsupport {

/// A single walled room, `length` x `width` m with a 3 m ceiling, the robot
/// at `start` (default (1.5, width / 2) facing +x), the dock near the
/// room's upper left corner, and trolleys at the given poses (centre,
/// heading: the handle is at -x).
inline hw::sim::World oneRoom(const std::vector<Pose2>& trolleys = {}, double length = 9.0, double width = 6.0,
                              const std::optional<Pose2>& start = std::nullopt) {
  hw::sim::World w;
  w.source = "test:one_room";
  w.default_ceiling = 3.0;
  w.solids.push_back(hw::sim::Prism::wall({0, 0}, {length, 0}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({length, 0}, {length, width}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({length, width}, {0, width}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({0, width}, {0, 0}, 0.2));
  w.start = start ? *start : Pose2{1.5, width / 2, 0.0};
  w.dock = {{1.6, width - 1.2, M_PI}, 0.8};
  for (const Pose2& t : trolleys) w.trolleys.push_back({t});
  w.fitBounds(0.5);
  return w;
}

/// oneRoom(length, width) split at x = length / 2 by a wall with a
/// `door` m wide door whose middle is at y = width / 2; the robot in the
/// west room.
inline hw::sim::World twoRooms(double length = 12.0, double width = 6.0, double door = 1.0,
                               const std::optional<Pose2>& start = std::nullopt) {
  hw::sim::World w = oneRoom({}, length, width, start ? start : std::optional<Pose2>(Pose2{1.5, width / 2, 0.0}));
  w.source = "test:two_rooms";
  const double x = length / 2, y0 = width / 2 - door / 2, y1 = width / 2 + door / 2;
  w.solids.push_back(hw::sim::Prism::wall({x, 0}, {x, y0}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({x, y1}, {x, width}, 0.2));
  return w;
}

/// Of `map`'s frontiers beyond x = `beyond` (twoRooms' east room: its
/// wall at length / 2 plus a margin), the one nearest that wall; nullptr
/// when there is none.
inline const world_model::Frontier* frontierBeyond(const world_model::HybridMap& map, double beyond) {
  const world_model::Frontier* best = nullptr;
  for (const world_model::Frontier& fr : map.frontiers)
    if (fr.target.x() > beyond && (!best || fr.target.x() < best->target.x())) best = &fr;
  return best;
}

class MissionFixture {
 public:
  explicit MissionFixture(hw::sim::World world, uint64_t seed = 1)
      : MissionFixture(std::move(world), skills::SkillsOptions{}, seed) {}
  /// With the skills' options changed (e.g. a shorter stuck_time).
  /// `bounded`: the world's bounds are the exploration area (as in `trolleybot run`).
  /// `world_model_options`: the mapper's (e.g. its latency).
  /// `faults`: the simulator's injected faults (sim.faults).
  MissionFixture(hw::sim::World world, const skills::SkillsOptions& skill_options, uint64_t seed = 1,
                 bool bounded = true, const world_model::WorldModelOptions& world_model_options = {},
                 const hw::sim::FaultOptions& faults = {})
      : world_model(world_model_options),
        skills(skill_options),
        sim(std::move(world), simOptions(robot, faults), seed),
        ctx(sim, robot, world_model, skills, inputsOf(sim.world(), bounded)) {
    nodes::registerMissionNodes(factory, &ctx);
  }

  /// Maps the scans taken while the robot stands still for `seconds`.
  void look(double seconds) {
    const double until = sim.clock().now() + seconds;
    while (sim.clock().now() < until) {
      sim.command({0.0, 0.0});
      sim.step();
      while (std::optional<Scan> s = sim.pollScan()) ctx.mapper.update(*s, ctx.holding());
    }
    ctx.now = sim.clock().now();
    ctx.state = {sim.pose(), sim.speed(), sim.steeringAngle()};
    ctx.mapper.updateLayout();
  }
  /// The camera sees these trolleys for as many frames as a known trolley
  /// needs (manipulation.min_sightings, 0.05 s apart, the last at now);
  /// the trolleys in view after the last.
  std::vector<int> see(const std::vector<Pose2>& trolleys) {
    std::vector<int> in_view;
    const int n = skills.manipulation.min_sightings;
    for (int i = 0; i < n; ++i)
      in_view = ctx.trolleys.observe(trolleys, ctx.now - 0.05 * (n - 1 - i), ctx.mapper.map().proposals).in_view;
    return in_view;
  }
  /// The target selection as SelectNextTarget calls it.
  skills::Target select() {
    skills::SelectionInput in;
    in.robot = sim.pose();
    in.map = &ctx.mapper.map();
    in.trolleys = &ctx.trolleys.trolleys();
    in.trolleys_in_view = ctx.trolleys_in_view;
    in.memory = &ctx.memory;
    in.area = &ctx.inputs.area;
    return ctx.selector.select(in, ctx.navigator.freeSpace());
  }
  /// Runs a tree (XML text) through the executive for at most `seconds`.
  nodes::MissionResult run(const std::string& xml, double seconds) {
    return execute(std::make_unique<bt::Tree>(
                       factory.createTreeFromText(xml, "", nodes::missionBlackboard(ctx.inputs), &sim.clock())),
                   seconds);
  }
  /// Runs a tree file (e.g. one of trees/) for at most `seconds`.
  nodes::MissionResult runFile(const std::string& path, double seconds) {
    return execute(std::make_unique<bt::Tree>(
                       factory.createTreeFromFile(path, "", nodes::missionBlackboard(ctx.inputs), &sim.clock())),
                   seconds);
  }
  nodes::MissionResult execute(std::unique_ptr<bt::Tree> t, double seconds) {
    tree = std::move(t);
    nodes::ExecutiveOptions o;
    o.max_sim_time = seconds;
    o.progress_period = 0.0;
    nodes::Executive exec(ctx, *tree, o);
    return exec.run();
  }

  /// The mission's events, one per line (for failure messages).
  std::string eventsText() const {
    std::string out;
    for (const nodes::MissionEvent& e : ctx.events) out += "  " + std::to_string(e.t) + " s: " + e.what + "\n";
    return out;
  }

  RobotModel robot;
  world_model::WorldModelOptions world_model;
  skills::SkillsOptions skills;
  hw::sim::Simulator sim;
  nodes::MissionContext ctx;
  bt::BehaviorTreeFactory factory;
  std::unique_ptr<bt::Tree> tree;

 private:
  static hw::sim::SimOptions simOptions(const RobotModel& r, const hw::sim::FaultOptions& faults) {
    hw::sim::SimOptions o;
    o.robot = r;
    o.faults = faults;
    return o;
  }
  /// As `trolleybot run` passes them: the dock, and the world's bounds as
  /// the exploration area (none when `bounded` is false).
  static nodes::MissionInputs inputsOf(const hw::sim::World& w, bool bounded = true) {
    nodes::MissionInputs in;
    in.dock = w.dock.pose;
    in.dock_radius = w.dock.radius;
    if (bounded) in.area = rectanglePolygon(w.bounds_min, w.bounds_max);
    return in;
  }
};

}  // namespace trolleybot::testsupport
