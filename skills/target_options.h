#pragma once
/// Options of the skills — target generation (paper Sec. IV-A), planning
/// and control (Sec. IV-D) — filled from the `skills` section of
/// params.yaml. The robot's limits are not here: they are robot.base.

#include <string>
#include <vector>

#include "common/option_table.h"
#include "skills/control/path_follower.h"
#include "skills/planning/hybrid_astar.h"

namespace trolleybot::skills {

/// explore_lite's frontier choice (m-explore, explore.launch's values):
/// cost = potential_scale · d · resolution − gain_scale · size · resolution,
/// d the straight-line distance [m] from the robot to the frontier's nearest
/// cell, size its cells at `resolution` (its code scales both terms by the
/// costmap's resolution; the map it is run on has 0.05 m).
struct ExploreLiteOptions {
  double potential_scale = 3.0;
  double gain_scale = 1.0;
  double resolution = 0.05;         ///< [m] of the costmap its costs are scaled with
  double min_frontier_size = 0.75;  ///< [m] shorter frontiers are ignored
  double progress_timeout = 30.0;   ///< [s] a goal the robot got no nearer to for this long is blacklisted
};

/// FAEL-style tour (Huang et al. 2023): the frontier viewpoints ordered to
/// maximise Σ gainᵢ·exp(−λ·tᵢ), tᵢ the travel time to viewpoint i along the
/// tour (path length / the base's speed; on the first leg the turn to face
/// it, at the base's yaw rate, when that takes longer), gain the unknown
/// cells a viewpoint would see.
struct FaelOptions {
  double lambda = 0.1;      ///< [1/s]
  double gain_range = 8.0;  ///< [m] the rays counting a viewpoint's unknown cells end here
  int gain_rays = 72;
  int two_opt_passes = 8;  ///< passes of 2-opt over the greedy tour
};

struct TargetOptions {
  double lambda2 = 0.8;  ///< λ2 of Eq. 6: viewpoint distance factor
  /// The frontier strategy (docs/exploration.md): tsppc (the paper's), frontier
  /// (nearest by path, Yamauchi 1997), explore_lite (m-explore's cost),
  /// greedy_seg (the robot's room first, then the nearest; Holz et al. 2010),
  /// fael (FAEL-style gain tour, Huang et al. 2023).
  std::string strategy = "tsppc";
  /// tsppc: frontiers in other separate rooms (T3) before those in corridors
  /// (T4), as in the paper; false: T3 and T4 are one group, ordered by the
  /// tour alone (docs/exploration.md).
  bool rooms_before_corridors = true;
  /// tsppc: frontiers in the robot's room (T2) before every other frontier,
  /// as in the paper; false: with the others.
  bool room_first = true;
  /// tsppc: T2 holds the frontiers of the robot's room also when that room
  /// is a corridor (the paper: only a separate room). The default departs
  /// from the paper: a corridor driven to its end shows most rooms through
  /// their doors, and a hall the layout calls a corridor for a while (it
  /// borders many rooms) is finished before the robot leaves it
  /// (docs/exploration.md, measured there).
  bool corridor_first = true;
  /// [m²] tsppc: frontier pieces beside an enclosed unknown pocket smaller
  /// than this (furniture shadows; the paper's frontiers lie on the outer
  /// contour of the known space and have none) form a last group T5, after
  /// the corridors; 0 = off (docs/exploration.md).
  double pocket_area = 0.0;
  /// tsppc: true: the tour runs through every group, T1 to T5, as in the
  /// paper; false (the default, a departure): through the first group that
  /// has a target only, the later ones planned when it is done. With the
  /// later groups in it, the open path must end among them: when they lie
  /// near the robot (the corridor it stands in), the tour enters the group
  /// it must finish first at its far end and sweeps back towards them
  /// (docs/exploration.md, measured there).
  bool later_groups_in_tour = false;
  /// tsppc: the robot's own leg to each target costs its path length plus
  /// this times what turning towards the target adds for a car-like base
  /// (forwardTurnLength less the straight distance: about π·R for a target
  /// behind). The paper's costs are path lengths only (0); a grid path has
  /// no heading, and a target behind the robot is driven to in reverse at a
  /// third of the speed, or after a turn (docs/exploration.md, measured
  /// there).
  double first_leg_turn = 0.0;
  /// [m] tsppc: the tour runs through the targets whose path from the robot
  /// is at most this longer than the nearest's (a receding horizon: farther
  /// pieces change before the robot gets there); 0 = all (the paper).
  double tour_horizon = 0.0;
  /// tsppc: the tour's legs between targets count this much of their path
  /// length, the robot's own leg all of it: 1 is the paper's TSP (every leg
  /// alike), 0 the nearest target. The legs after the first are never driven
  /// as planned (each piece reached changes the pieces), so they are worth
  /// less than the one that is (docs/exploration.md, measured there).
  double later_legs_weight = 1.0;
  ExploreLiteOptions explore_lite;
  FaelOptions fael;
  bool isValid(std::string* why) const;
};

/// The strategies' names, in the order the bench reports them.
const std::vector<std::string>& selectionStrategies();

/// What target selection considers and what it remembers (paper Sec. IV-A–C; skills::TargetMemory).
struct SelectionOptions {
  double frontier_done_radius = 1.0;  ///< [m] exploring a target is done when no frontier point is this near
  double blacklist_radius = 1.0;      ///< [m] targets this near one that failed are not selected again
  int max_deferrals = 2;     ///< a failed approach, grasp or return puts the trolley off this often, then gives up
  double defer_time = 60.0;  ///< [s] for this long
  /// A proposal or trolley the selection found no way to this many times in
  /// a row is put off (max_deferrals times), then given up.
  int drops_to_put_off = 3;
  int tsp_iterations = 300;       ///< kicks of the TSP-PC local search per selection (no clock)
  int max_frontier_targets = 60;  ///< the nearest frontier pieces (straight line) enter the TSP
  /// The costs between targets (a tour's legs after the first) may cross
  /// unknown cells: two frontiers with unseen floor between them are near,
  /// not a detour through the known space apart. The robot's own leg stays
  /// in the known space (it decides what is reachable). Used by the tours
  /// (tsppc, fael).
  bool tour_through_unknown = false;
  double goal_search_radius = 2.0;  ///< [m] around a frontier point, where a goal pose is looked for
  /// Frontiers given up after failed navigations (not those reached and
  /// still open) are tried again this often, when nothing else is left:
  /// the map and the robot's start have changed since, and a room whose
  /// frontiers were given up early would otherwise never be explored.
  int frontier_retries = 1;
  /// A frontier target done (reached, or no longer a frontier) this often
  /// within blacklist_radius of one place, and selected there again, is not
  /// selected again: it keeps coming back (the face of a counter seen, then
  /// lost, can hold the robot for hundreds of seconds); 0 = off.
  int max_frontier_visits = 3;
  bool isValid(std::string* why) const;
};

/// Driving to a goal: re-planning and looking from a viewpoint (skills::Navigator, NavigateTo).
struct NavigationOptions {
  double replan_period = 1.0;  ///< [s] the path is checked against the map this often
  int max_replans = 4;         ///< per navigation, before it fails
  /// [m] a block further along the path than this does not re-plan yet: it
  /// is checked again next period (someone walking across a corridor far
  /// ahead has usually gone by the time the robot gets there); a block that
  /// stays comes within it as the robot drives on. 0 = the whole path.
  /// 3 m since stop 45: ten faulty office missions lost two trolleys to
  /// navigations that used up their re-plans on blocks up to 11 m ahead
  /// (docs/RELIABILITY.md).
  double block_horizon = 3.0;
  double stall_time = 5.0;  ///< [s] no progress this long while driving: re-plan (a straight move fails)
  /// [m] a frontier the robot could not drive to is looked at once from a
  /// viewpoint up to this far (a pose in open space with a line of sight
  /// to it: a room seen only through its door is looked into from the
  /// door); 0 = off.
  double viewpoint_range = 3.0;
  /// Hybrid A* expansions one navigation request may spend over all its
  /// goal candidates (each may search three times: at the margin, at half
  /// and at a fifth of it), as a multiple of planning.max_expansions; the
  /// pose candidates left are then skipped (0 = no limit). Office seed 19 (stop
  /// 55): an approach whose pre-grasp candidates all ran out of budget
  /// planned for 95 s of simulated time while the robot stood, three times
  /// over, until the progress check ended the mission.
  double request_budget = 4.0;
  bool isValid(std::string* why) const;
};

/// The act stage's safety guard (nodes/safety_guard.h).
struct SafetyOptions {
  double margin = 0.03;  ///< [m] the safety check stops a command bringing the footprint this near a return
  /// [s] stopped by the safety check this long within twice this span: the
  /// navigation fails with that reason (the tree backs up or re-plans)
  /// instead of waiting for the stall timer to re-plan into the same return
  /// (or creeping along it between single stopped periods).
  double stop_patience = 1.0;
  /// [s] no LiDAR frame for this long: the robot stops until one arrives (it
  /// does not drive blind through a burst of lost frames). Such a stop is not
  /// an obstacle ahead: it does not count towards stop_patience.
  double scan_timeout = 0.5;
  /// [m] a held load's outline, where the grasp put it, is grown by this
  /// for the check (what its estimate may be off by); returns within it,
  /// and 1 cm beyond, are the load's own and masked out. The mapper's
  /// wider mask (world_model.mapper.self_mask_margin) hid a wall beside the
  /// load from the check until the load touched it.
  double load_allowance = 0.02;
  /// The held load's pose fitted to its own returns once per grasp
  /// (nodes::fitHeldLoad), not taken from the camera's estimate alone: under
  /// a drifting odometry that estimate was a few centimetres off and the
  /// load's own rails stopped the robot "a return within 3 cm ahead". Fitted
  /// to one scan, it took a wall just ahead of the load for the load's front
  /// and pulled it into the load's mask, which hid it from the safety check
  /// (MissionLoop.TheSafetyGuardSeesAWallJustAheadOfAHeldLoad). So it waits
  /// until the base has turned 10° since the grasp and fits only the
  /// returns that stayed put in the base frame (nodes::persistentReturns).
  /// Off by default until a bench shows what it does to whole missions.
  bool fit_load = false;
  bool isValid(std::string* why) const;
};

/// Inspecting proposals, matching detections, approaching and grasping a trolley.
struct ManipulationOptions {
  double pre_grasp_distance = 1.0;       ///< [m] the coarse approach stops this far behind the handle
  double inspect_dwell = 1.0;            ///< [s] a look at a proposal lasts this long
  double trolley_match_distance = 0.8;   ///< [m] a detection this near a known trolley is that trolley
  double proposal_match_distance = 1.0;  ///< [m] a detection this near a proposal confirms it
  /// A detection of nothing known starts a tentative trolley; it becomes a
  /// known one (a target, a proposal confirmed) once seen this often, each
  /// sighting within confirm_window of the one before. A detector's false
  /// positive is a single frame somewhere; a trolley in view is seen frame
  /// after frame.
  int min_sightings = 3;
  double confirm_window = 0.25;  ///< [s]
  /// A seen trolley's estimate is the mean of its sightings, but once it
  /// has this many each new one weighs 1 / (sighting_memory + 1) and the
  /// estimate so far the rest (an exponential mean over about that many
  /// camera frames). The map frame moves under the trolley when the
  /// localisation corrects the pose: detections from before a correction
  /// are in the old frame, and a plain mean of a hundred of them kept the
  /// estimate 0.2 m from where the newest put it, so that three grasps
  /// missed the handle (terminal seed 4, stop 52). 0: the mean of all.
  int sighting_memory = 20;
  /// A seen trolley in clear view — 1 m to gone_range from the camera,
  /// inside its field of view less 5° a side, no occupied map cell between
  /// — and not detected for this many camera frames in a row is gone
  /// (someone moved it): it is no target any more, and a detection
  /// elsewhere is a new trolley. 0: never.
  int gone_after = 20;
  double gone_range = 4.0;  ///< [m]
  /// The LiDAR's say: a frame without a detection counts only when the
  /// newest scan has fewer than gone_returns band-height returns inside
  /// the trolley's footprint grown by gone_margin (off the map's walls),
  /// and none in front of it on the camera's line (a person between). A
  /// trolley the camera misses is still there for the LiDAR; a moved one
  /// leaves floor. 0: the camera alone.
  int gone_returns = 3;
  double gone_margin = 0.15;  ///< [m]
  /// [m] the trolley's footprint grown by this is ignored by the safety check on the final approach
  double approach_ignore_margin = 0.15;
  /// [m] ... but the final approach stops, arrived, once the base's footprint
  /// would come this near one of those returns below approach_contact_below:
  /// the trolley's frame, not its handle bar (which passes over the bumper).
  /// At the grasp pose the bumper stands 5 cm from the frame; an estimate
  /// too deep drove it into the frame (terminal seed 1, stop 52). 0: off.
  double approach_contact = 0.02;
  double approach_contact_below = 0.8;  ///< [m] above the floor
  /// [m] a grasped trolley's footprint grown by this is cleared in the map (it moves with the robot)
  double grasp_clear_margin = 0.2;
  double approach_position_tolerance = 0.06;  ///< [m] the final approach ends this near the grasp pose
  double approach_heading_tolerance = 0.06;   ///< [rad]
  bool isValid(std::string* why) const;
};

/// The worker model (common/workers.h): how many threads think for the
/// control loop, and how much of each kind of work one control period buys
/// on the reference machine (a job asked in period k is due at
/// k + ⌈work / W⌉). Larger W: results come sooner in simulated time (and the
/// loop waits longer for them on a slower machine).
struct WorkerOptions {
  int threads = 2;  ///< 0: every job runs on the loop's thread when asked for (the same results)
  /// W of planning: search expansions (and checker builds: grid cells / 200) per period.
  double planning_per_period = 6000;
  /// W of target selection: its units (cells settled by the path-cost oracle, footprint checks) per period.
  double selection_per_period = 200000;
  bool isValid(std::string* why) const;
};

struct SkillsOptions {
  TargetOptions targets;
  SelectionOptions selection;
  NavigationOptions navigation;
  SafetyOptions safety;
  ManipulationOptions manipulation;
  WorkerOptions workers;
  HybridAStarOptions planning;
  /// The controller's tuning; its limits come from robot.base (nmpcOptionsFor).
  NmpcOptions nmpc;
  PathFollowerOptions follower;
};

const OptionTable<SkillsOptions>& skillsOptionTable();
/// The `skills.planning` section's table (HybridAStarOptions::isValid checks with it).
const OptionTable<HybridAStarOptions>& skillsPlanningOptionTable();
/// The tables PathSmootherOptions, NmpcOptions and PathFollowerOptions check with.
const OptionTable<PathSmootherOptions>& skillsSmootherOptionTable();
const OptionTable<NmpcOptions>& skillsNmpcOptionTable();
const OptionTable<PathFollowerOptions>& skillsFollowerOptionTable();

SkillsOptions loadSkillsOptions(const YamlNode& section);

}  // namespace trolleybot::skills
