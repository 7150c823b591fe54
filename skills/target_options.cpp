#include "skills/target_options.h"

#include "common/yaml_node.h"

namespace trolleybot::skills {

const std::vector<std::string>& selectionStrategies() {
  static const std::vector<std::string> names{"tsppc", "frontier", "explore_lite", "greedy_seg", "fael"};
  return names;
}

namespace {
const OptionTable<ExploreLiteOptions>& exploreLiteOptionTable() {
  using O = ExploreLiteOptions;
  static const auto t =
      OptionTable<O>()
          .number("potential_scale", &O::potential_scale, 0.0, 1000.0, "", "weight of the distance")
          .number("gain_scale", &O::gain_scale, 0.0, 1000.0, "", "weight of the frontier's size")
          .number("resolution", &O::resolution, 0.01, 1.0, "m", "the costmap resolution its costs are scaled with")
          .number("min_frontier_size", &O::min_frontier_size, 0.0, 100.0, "m", "shorter frontiers are ignored")
          .number("progress_timeout", &O::progress_timeout, 1.0, 3600.0, "s",
                  "a goal the robot got no nearer to for this long is blacklisted");
  return t;
}

const OptionTable<FaelOptions>& faelOptionTable() {
  using O = FaelOptions;
  static const auto t =
      OptionTable<O>()
          .number("lambda", &O::lambda, 0.0, 100.0, "1/s", "λ of gain·exp(−λ·t), t the travel time to a viewpoint")
          .number("gain_range", &O::gain_range, 0.5, 100.0, "m", "a viewpoint's gain counts unknown cells this near")
          .integer("gain_rays", &O::gain_rays, 4, 3600, "rays per viewpoint counting its gain")
          .integer("two_opt_passes", &O::two_opt_passes, 0, 1000, "2-opt passes over the greedy tour");
  return t;
}

const OptionTable<TargetOptions>& targetOptionTable() {
  using O = TargetOptions;
  static const auto t =
      OptionTable<O>()
          .number("lambda2", &O::lambda2, 0.01, 0.99, "", "λ2: viewpoint at λ2·min(d_range, |c r|) from a proposal")
          .choice("strategy", &O::strategy, selectionStrategies(),
                  "frontier target selection: tsppc (the paper's) or a baseline (docs/exploration.md)")
          .flag("rooms_before_corridors", &O::rooms_before_corridors,
                "tsppc: frontiers in other rooms (T3) before those in corridors (T4); false: one group")
          .flag("room_first", &O::room_first, "tsppc: frontiers in the robot's room (T2) before every other frontier")
          .flag("corridor_first", &O::corridor_first,
                "tsppc: T2 also holds the robot's corridor's frontiers when it stands in one")
          .number("pocket_area", &O::pocket_area, 0.0, 10000.0, "m²",
                  "tsppc: frontiers beside an enclosed unknown pocket smaller than this come last (T5); 0 = off")
          .flag("later_groups_in_tour", &O::later_groups_in_tour,
                "tsppc: the tour runs through every group; false: through the first group with a target only")
          .number("tour_horizon", &O::tour_horizon, 0.0, 10000.0, "m",
                  "tsppc: the tour runs through the targets at most this much farther by path than the nearest; "
                  "0 = all")
          .number("first_leg_turn", &O::first_leg_turn, 0.0, 100.0, "",
                  "tsppc: the robot's leg to a target also costs this times what a forward turn towards it adds; "
                  "0 = path length only")
          .number("later_legs_weight", &O::later_legs_weight, 0.0, 1.0, "",
                  "tsppc: the tour's legs between targets count this much of their length, the robot's own leg all "
                  "of it; 1 = the paper's TSP, 0 = the nearest target")
          .section<ExploreLiteOptions>(
              "explore_lite", [](O& o) -> ExploreLiteOptions& { return o.explore_lite; }, exploreLiteOptionTable(),
              "strategy explore_lite: m-explore's frontier cost")
          .section<FaelOptions>(
              "fael", [](O& o) -> FaelOptions& { return o.fael; }, faelOptionTable(),
              "strategy fael: the FAEL-style gain tour");
  return t;
}

const OptionTable<SelectionOptions>& selectionOptionTable() {
  using O = SelectionOptions;
  static const auto t =
      OptionTable<O>()
          .number("frontier_done_radius", &O::frontier_done_radius, 0.1, 10.0, "m",
                  "exploring is done when no frontier point is this near the target")
          .number("blacklist_radius", &O::blacklist_radius, 0.0, 10.0, "m",
                  "targets this near one that failed are not selected again")
          .integer(
              "max_deferrals", &O::max_deferrals, 0, 100,
              "a failed approach, grasp or return (or no path to its pre-grasp pose) puts the trolley off this often, "
              "then it is given up")
          .number("defer_time", &O::defer_time, 0.0, 3600.0, "s", "for this long")
          .integer("drops_to_put_off", &O::drops_to_put_off, 1, 1000,
                   "a proposal or trolley the selection finds no way to this often in a row is put off")
          .integer("tsp_iterations", &O::tsp_iterations, 0, 1000000, "TSP-PC kicks per selection (no clock)")
          .integer("max_frontier_targets", &O::max_frontier_targets, 1, 1000,
                   "the nearest frontier pieces enter the TSP")
          .flag("tour_through_unknown", &O::tour_through_unknown,
                "the costs between targets may cross unknown cells (the robot's own leg stays in known space)")
          .number("goal_search_radius", &O::goal_search_radius, 0.2, 10.0, "m",
                  "around a frontier point, where a goal pose is looked for")
          .integer("frontier_retries", &O::frontier_retries, 0, 100,
                   "frontiers given up after failed navigations are tried again this often when nothing else is left")
          .integer("max_frontier_visits", &O::max_frontier_visits, 0, 1000,
                   "a frontier done this often at one place and back again is not selected again (0 = off)");
  return t;
}

const OptionTable<NavigationOptions>& navigationOptionTable() {
  using O = NavigationOptions;
  static const auto t =
      OptionTable<O>()
          .number("replan_period", &O::replan_period, 0.1, 60.0, "s", "the path is checked against the map this often")
          .integer("max_replans", &O::max_replans, 0, 100, "per navigation, before it fails")
          .number("block_horizon", &O::block_horizon, 0.0, 1000.0, "m",
                  "a block further along the path than this is checked again next period, not re-planned for yet "
                  "(0 = the whole path)")
          .number("stall_time", &O::stall_time, 0.5, 600.0, "s",
                  "no progress this long while driving: re-plan (a straight move fails)")
          .number("viewpoint_range", &O::viewpoint_range, 0.0, 20.0, "m",
                  "a frontier the robot could not drive to is looked at once from a viewpoint this near (0 = off)")
          .number("request_budget", &O::request_budget, 0.0, 1000.0, "",
                  "Hybrid A* expansions one navigation request may spend over all its goal candidates, in "
                  "planning.max_expansions; the candidates left are skipped (0 = no limit)");
  return t;
}

const OptionTable<SafetyOptions>& safetyOptionTable() {
  using O = SafetyOptions;
  static const auto t =
      OptionTable<O>()
          .number("margin", &O::margin, 0.0, 1.0, "m",
                  "the safety check stops a command bringing the footprint this near a return")
          .number(
              "stop_patience", &O::stop_patience, 0.05, 600.0, "s",
              "stopped by the safety check this long within twice this span: the navigation fails (the tree recovers)")
          .number("scan_timeout", &O::scan_timeout, 0.05, 60.0, "s",
                  "no LiDAR frame for this long: the robot stops until one arrives")
          .number("load_allowance", &O::load_allowance, 0.0, 0.15, "m",
                  "a held load's outline, where the grasp put it, grown by this for the check (returns within it are "
                  "the load's)")
          .flag("fit_load", &O::fit_load,
                "the held load's pose fitted to its own returns once per grasp, after the base turned 10° (the "
                "returns that stayed put: a wall ahead moves in the base frame, the load does not)");
  return t;
}

const OptionTable<ManipulationOptions>& manipulationOptionTable() {
  using O = ManipulationOptions;
  static const auto t =
      OptionTable<O>()
          .number("pre_grasp_distance", &O::pre_grasp_distance, 0.2, 5.0, "m",
                  "the coarse approach stops this far behind the handle")
          .number("inspect_dwell", &O::inspect_dwell, 0.0, 60.0, "s", "a look at a proposal lasts this long")
          .number("trolley_match_distance", &O::trolley_match_distance, 0.05, 5.0, "m",
                  "a detection this near a known trolley is that trolley")
          .integer("min_sightings", &O::min_sightings, 1, 1000,
                   "a detection of nothing known becomes a known trolley once seen this often")
          .number("confirm_window", &O::confirm_window, 0.0, 600.0, "s",
                  "each of those sightings within this of the one before")
          .integer("sighting_memory", &O::sighting_memory, 0, 1000000,
                   "a seen trolley's estimate is an exponential mean over about this many sightings, so that it "
                   "follows the localisation's corrections (0: the mean of all)")
          .integer("gone_after", &O::gone_after, 0, 100000,
                   "camera frames a seen trolley in clear view goes undetected before it counts as gone (0: never)")
          .number("gone_range", &O::gone_range, 1.0, 100.0, "m", "clear view: up to this far from the camera")
          .integer("gone_returns", &O::gone_returns, 0, 100000,
                   "a frame without a detection counts only with fewer LiDAR returns than this in the trolley's "
                   "footprint and none in front of it (0: the camera alone)")
          .number("gone_margin", &O::gone_margin, 0.0, 2.0, "m", "that footprint grown by this")
          .number("proposal_match_distance", &O::proposal_match_distance, 0.05, 5.0, "m",
                  "a detection this near a proposal confirms it")
          .number("approach_ignore_margin", &O::approach_ignore_margin, 0.0, 1.0, "m",
                  "the trolley's footprint grown by this is ignored by the safety check on the final approach")
          .number("approach_contact", &O::approach_contact, 0.0, 0.2, "m",
                  "... but the final approach stops there (arrived) once the footprint would come this near one of "
                  "its returns below approach_contact_below: the trolley's frame, where the estimate put it too deep "
                  "(0: off)")
          .number("approach_contact_below", &O::approach_contact_below, 0.1, 2.0, "m",
                  "returns below this height are the trolley's frame (its handle bar, higher, passes over the bumper)")
          .number("grasp_clear_margin", &O::grasp_clear_margin, 0.0, 1.0, "m",
                  "a grasped trolley's footprint grown by this is cleared in the map")
          .number("approach_position_tolerance", &O::approach_position_tolerance, 0.005, 1.0, "m",
                  "the final approach ends this near the grasp pose")
          .number("approach_heading_tolerance", &O::approach_heading_tolerance, 0.005, 1.0, "rad", "");
  return t;
}

const OptionTable<PathSmootherOptions>& smootherOptionTable() {
  using O = PathSmootherOptions;
  static const auto t =
      OptionTable<O>()
          .integer("iterations", &O::iterations, 0, 10000, "gradient iterations (0: off)")
          .number("smooth_weight", &O::smooth_weight, 0.0, 0.5, "", "the pull towards straight")
          .number("obstacle_weight", &O::obstacle_weight, 0.0, 10.0, "", "the push from obstacles")
          .number("push_clearance", &O::push_clearance, 0.0, 2.0, "m", "beyond the margin, where the push acts")
          .number("curvature_slack", &O::curvature_slack, 1.0, 2.0, "",
                  "the bound: max(the path's, slack x the planning limit)");
  return t;
}

const OptionTable<HybridAStarOptions>& planningOptionTable() {
  using O = HybridAStarOptions;
  static const auto t =
      OptionTable<O>()
          .number("xy_resolution", &O::xy_resolution, 0.02, 2.0, "m", "search cells")
          .integer("heading_bins", &O::heading_bins, 8, 720, "")
          .number("step", &O::step, 0.02, 5.0, "m", "arc length of one motion primitive")
          .integer("steer_samples", &O::steer_samples, 3, 41, "steering angles from -max to +max (odd)")
          .number("steer_fraction", &O::steer_fraction, 0.1, 1.0, "", "of the steering limit the paths use")
          .flag("allow_reverse", &O::allow_reverse, "")
          .number("reverse_penalty", &O::reverse_penalty, 1.0, 100.0, "", "cost factor of reversing")
          .number("switch_penalty", &O::switch_penalty, 0.0, 100.0, "m", "added at a change of direction")
          .number("clearance_margin", &O::clearance_margin, 0.0, 2.0, "m", "kept between the footprint and obstacles")
          .number("steer_penalty", &O::steer_penalty, 0.0, 100.0, "m/rad", "per metre driven with the wheel turned")
          .number("steer_change_penalty", &O::steer_change_penalty, 0.0, 100.0, "m/rad",
                  "per change of the steering angle")
          .flag("unknown_blocks", &O::unknown_blocks, "unknown cells are obstacles")
          .number("heuristic_weight", &O::heuristic_weight, 1.0, 10.0, "", "f = g + w·h (weighted A*)")
          .integer("analytic_every", &O::analytic_every, 1, 1000, "try the Reeds–Shepp shot every N expansions")
          .number("analytic_heuristic_radius", &O::analytic_heuristic_radius, 0.0, 1e6, "m",
                  "within this of the goal the heuristic also takes the Reeds–Shepp length")
          .integer("max_expansions", &O::max_expansions, 1, 100000000, "the search budget (no clock)")
          .number("escape_margin", &O::escape_margin, 0.0, 1.0, "m",
                  "a blocked start may be left by states whose body keeps this clear")
          .number("escape_radius", &O::escape_radius, 0.0, 20.0, "m", "... within this of the start")
          .section<PathSmootherOptions>(
              "smoother", [](O& o) -> PathSmootherOptions& { return o.smoother; }, smootherOptionTable(),
              "Dolgov et al. 2010, every path found")
          .require([](const O& o) { return o.steer_samples % 2 == 1; }, "steer_samples must be odd");
  return t;
}

const OptionTable<NmpcOptions>& nmpcOptionTable() {
  using O = NmpcOptions;
  static const auto t = OptionTable<O>()
                            .integer("horizon", &O::horizon, 2, 200, "N steps")
                            .number("dt", &O::dt, 0.01, 1.0, "s", "")
                            .number("w_position", &O::w_position, 0.0, 1e6, "", "per m² of position error")
                            .number("w_heading", &O::w_heading, 0.0, 1e6, "", "per rad²")
                            .number("w_speed", &O::w_speed, 0.0, 1e6, "", "per (m/s)²")
                            .number("w_accel", &O::w_accel, 0.0, 1e6, "", "")
                            .number("w_steer", &O::w_steer, 0.0, 1e6, "", "")
                            .number("w_accel_rate", &O::w_accel_rate, 0.0, 1e6, "", "per (m/s²)² and step")
                            .number("w_steer_rate", &O::w_steer_rate, 0.0, 1e6, "", "per rad² and step")
                            .number("terminal_factor", &O::terminal_factor, 0.0, 1e6, "", "")
                            .integer("max_iterations", &O::max_iterations, 1, 10000, "Ipopt's (no clock)")
                            .flag("warm_start_duals", &O::warm_start_duals,
                                  "start from the last solve's multipliers too (fewer barrier iterations)")
                            .number("warm_mu_init", &O::warm_mu_init, 1e-12, 1.0, "",
                                    "the barrier parameter a warm start of the multipliers begins at");
  return t;
}

const OptionTable<PathFollowerOptions>& followerOptionTable() {
  using O = PathFollowerOptions;
  static const auto t =
      OptionTable<O>()
          .number("max_lateral_accel", &O::max_lateral_accel, 0.01, 20.0, "m/s²", "curve speed")
          .number("stop_decel", &O::stop_decel, 0.01, 20.0, "m/s²", "the profile's braking")
          .number("start_accel", &O::start_accel, 0.01, 20.0, "m/s²", "the reference's start from rest")
          .number("goal_position_tolerance", &O::goal_position_tolerance, 0.01, 5.0, "m", "")
          .number("goal_heading_tolerance", &O::goal_heading_tolerance, 0.001, 3.14, "rad", "")
          .number("cusp_tolerance", &O::cusp_tolerance, 0.01, 2.0, "m", "a change of direction is reached within this")
          .number("max_cross_track", &O::max_cross_track, 0.05, 10.0, "m", "farther is off the path (re-plan)")
          .number("steer_rate_fraction", &O::steer_rate_fraction, 0.05, 1.0, "",
                  "of the steering rate the speed profile plans with")
          .number("min_turn_speed", &O::min_turn_speed, 0.01, 5.0, "m/s", "")
          .number("clearance_slow_speed", &O::clearance_slow_speed, 0.01, 5.0, "m/s",
                  "near obstacles: the profile's speed at zero body clearance")
          .number("clearance_full_speed", &O::clearance_full_speed, 0.01, 10.0, "m",
                  "the body clearance from which the profile may drive at full speed")
          .integer("solve_every", &O::solve_every, 1, 100,
                   "the NMPC is solved every N-th control period, its command held between (fast profile: 2)");
  return t;
}

const OptionTable<WorkerOptions>& workerOptionTable() {
  using O = WorkerOptions;
  static const auto t =
      OptionTable<O>()
          .integer("threads", &O::threads, 0, 16,
                   "threads that plan and select for the control loop (0: on the loop's thread; the same mission)")
          .number("planning_per_period", &O::planning_per_period, 1.0, 1e8, "units",
                  "search expansions (and checker builds, grid cells / 200) one control period buys")
          .number("selection_per_period", &O::selection_per_period, 1.0, 1e8, "units",
                  "target selection's work (oracle cells settled, footprint checks) one control period buys");
  return t;
}

}  // namespace

const OptionTable<SkillsOptions>& skillsOptionTable() {
  using O = SkillsOptions;
  static const auto t =
      OptionTable<O>()
          .section<TargetOptions>(
              "targets", [](O& o) -> TargetOptions& { return o.targets; }, targetOptionTable(), "Sec. IV-A")
          .section<SelectionOptions>(
              "selection", [](O& o) -> SelectionOptions& { return o.selection; }, selectionOptionTable(),
              "what target selection considers and remembers, Sec. IV-A-C")
          .section<NavigationOptions>(
              "navigation", [](O& o) -> NavigationOptions& { return o.navigation; }, navigationOptionTable(),
              "re-planning, viewpoints")
          .section<SafetyOptions>(
              "safety", [](O& o) -> SafetyOptions& { return o.safety; }, safetyOptionTable(),
              "the act stage's safety guard")
          .section<ManipulationOptions>(
              "manipulation", [](O& o) -> ManipulationOptions& { return o.manipulation; }, manipulationOptionTable(),
              "inspecting, matching detections, approaching and grasping")
          .section<WorkerOptions>(
              "workers", [](O& o) -> WorkerOptions& { return o.workers; }, workerOptionTable(),
              "the worker model: threads, and the work one control period buys")
          .section<HybridAStarOptions>(
              "planning", [](O& o) -> HybridAStarOptions& { return o.planning; }, planningOptionTable(),
              "Hybrid A*, Sec. IV-D")
          .section<NmpcOptions>(
              "nmpc", [](O& o) -> NmpcOptions& { return o.nmpc; }, nmpcOptionTable(),
              "Sec. IV-D; the limits are robot.base's")
          .section<PathFollowerOptions>(
              "follower", [](O& o) -> PathFollowerOptions& { return o.follower; }, followerOptionTable(),
              "the NMPC's reference from a path");
  return t;
}

bool TargetOptions::isValid(std::string* why) const { return targetOptionTable().check(*this, why); }
bool SelectionOptions::isValid(std::string* why) const { return selectionOptionTable().check(*this, why); }
bool NavigationOptions::isValid(std::string* why) const { return navigationOptionTable().check(*this, why); }
bool SafetyOptions::isValid(std::string* why) const { return safetyOptionTable().check(*this, why); }
bool ManipulationOptions::isValid(std::string* why) const { return manipulationOptionTable().check(*this, why); }
bool WorkerOptions::isValid(std::string* why) const { return workerOptionTable().check(*this, why); }

SkillsOptions loadSkillsOptions(const YamlNode& section) {
  SkillsOptions o;
  skillsOptionTable().read(section, &o);
  return o;
}

const OptionTable<HybridAStarOptions>& skillsPlanningOptionTable() { return planningOptionTable(); }
const OptionTable<PathSmootherOptions>& skillsSmootherOptionTable() { return smootherOptionTable(); }
const OptionTable<NmpcOptions>& skillsNmpcOptionTable() { return nmpcOptionTable(); }
const OptionTable<PathFollowerOptions>& skillsFollowerOptionTable() { return followerOptionTable(); }

}  // namespace trolleybot::skills
