#include "world_model/options.h"

#include "common/yaml_node.h"

namespace trolleybot::world_model {

const OptionTable<GroundCeilingOptions>& groundCeilingOptionTable() {
  using O = GroundCeilingOptions;
  static const auto t =
      OptionTable<O>()
          .degrees("theta_thresh_deg", &O::theta_thresh, 0.1, 89.9,
                   "θ_thresh: tilt below which a pixel continues floor/ceiling")
          .number("h_thresh", &O::h_thresh, 0.01, 10.0, "m", "h_thresh: max height change within a floor/ceiling")
          .integer("min_cluster_points", &O::min_cluster_points, 1, 1000000, "clusters with fewer points are dropped")
          .number("max_fit_residual", &O::max_fit_residual, 0.001, 1.0, "m",
                  "line-fit rms above which a pixel is not on a flat surface (~ range noise σ)");
  return t;
}

const OptionTable<WallSeparatorOptions>& wallSeparatorOptionTable() {
  using O = WallSeparatorOptions;
  static const auto t =
      OptionTable<O>()
          .number("lambda1", &O::lambda1, 0.01, 0.999, "", "λ1: P_contour keeps points above λ1·h_ceiling")
          .number("d_thresh", &O::d_thresh, 0.01, 100.0, "m", "d_thresh: range jump that marks an occluder")
          .number("layer_height", &O::layer_height, 0.005, 5.0, "m", "height of one polar-scan layer")
          .number("image_resolution", &O::image_resolution, 0.005, 1.0, "m/px", "wall projection image")
          .number("robot_size", &O::robot_size, 0.0, 5.0, "m", "dilation of the wall projection")
          .number("max_occluder_width", &O::max_occluder_width, 0.05, 50.0, "m",
                  "widest stretch removed as an occluder (not in the paper)")
          .flag("row_polar_scan", &O::row_polar_scan,
                "Eq. 3 also per beam row, not only per height layer (not in the paper)")
          .number(
              "wall_depth_margin", &O::wall_depth_margin, 0.0, 10.0, "m",
              "in a wall polygon but off the wall below its column's contour: non-arch (not in the paper; 0 = off)");
  return t;
}

const OptionTable<ObjectProposalOptions>& objectProposalOptionTable() {
  using O = ObjectProposalOptions;
  static const auto t =
      OptionTable<O>()
          .interval("s_thresh", &O::s_lower, &O::s_upper, 0.0, 100.0, "m²", "footprint area")
          .interval("v_thresh", &O::v_lower, &O::v_upper, 0.0, 100.0, "m³", "convex-hull volume")
          .interval("I_thresh1", &O::i1_lower, &O::i1_upper, 1.0, 100.0, "", "I_max / I_mid")
          .interval("I_thresh2", &O::i2_lower, &O::i2_upper, 1.0, 100.0, "", "I_mid / I_min")
          .number("resolution", &O::resolution, 0.005, 1.0, "m/px", "floor projection of P_non_arch (not in the paper)")
          .number("cluster_gap", &O::cluster_gap, 0.0, 2.0, "m",
                  "P_non_arch gaps up to this are closed into one object (not in the paper)")
          .integer("min_cluster_points", &O::min_cluster_points, 1, 1000000,
                   "smaller clusters are noise (not in the paper)")
          .number("min_height", &O::min_height, 0.0, 0.99, "m",
                  "lower points are floor residue and join no object (not in the paper)")
          .number("max_height", &O::max_height, 0.1, 10.0, "m",
                  "higher points join no object either (not in the paper)")
          .require([](const O& o) { return o.max_height > o.min_height; }, "max_height must be above min_height");
  return t;
}

const OptionTable<OccupancyOptions>& occupancyOptionTable() {
  using O = OccupancyOptions;
  static const auto t =
      OptionTable<O>()
          .number("resolution", &O::resolution, 0.01, 1.0, "m", "voxel and cell size")
          .interval("band", &O::band_low, &O::band_high, 0.0, 10.0, "m",
                    "occupied voxels in this height band block the robot")
          .number("max_range", &O::max_range, 0.1, 200.0, "m", "beams are cut here")
          .number("near_range", &O::near_range, 0.0, 200.0, "m", "cells seen within this are seen near (object search)")
          .number("pass_over_margin", &O::pass_over_margin, 0.0, 10.0, "m",
                  "a beam this far above a cell's highest return passes over it: no miss")
          .number("forget_moved_after", &O::forget_moved_after, 0.0, 1e6, "s",
                  "a band cell hit where it was free, then unhit this long, is free again (0: never)");
  return t;
}

const OptionTable<RoomSegmentationOptions>& roomSegmentationOptionTable() {
  using O = RoomSegmentationOptions;
  static const auto t =
      OptionTable<O>()
          .number("max_furniture_area", &O::max_furniture_area, 0.0, 100.0, "m²",
                  "obstacle islands up to this are furniture (ignored for the partition)")
          .number("max_furniture_extent", &O::max_furniture_extent, 0.0, 100.0, "m", "... and no longer than this")
          .number(
              "wall_piece_min_length", &O::wall_piece_min_length, 0.0, 100.0, "m",
              "an island at least this long (its box's diagonal) ... (0 = every furniture-sized island is furniture)")
          .number("wall_piece_max_thickness", &O::wall_piece_max_thickness, 0.0, 10.0, "m",
                  "... and at most this thick on average (area / length) is a piece of wall, not furniture")
          .number("min_core_area", &O::min_core_area, 0.0, 100.0, "m²", "smaller regions always merge where they meet")
          .number("min_room_area", &O::min_room_area, 0.0, 1000.0, "m²", "smaller segments join a neighbour")
          .number("max_door_width", &O::max_door_width, 0.1, 20.0, "m", "wider narrowings are no door")
          .number("door_ratio", &O::door_ratio, 0.01, 1.0, "",
                  "a narrowing is a door below this share of the smaller room's peak distance")
          .integer("corridor_min_neighbours", &O::corridor_min_neighbours, 0, 100,
                   "the paper's rule: more neighbours than this make a corridor")
          .number("min_shared_border", &O::min_shared_border, 0.0, 10.0, "m",
                  "rooms are neighbours when their border is at least this long (0 = any touch)")
          .number("max_wall_gap", &O::max_wall_gap, 0.0, 20.0, "m",
                  "a gap along a wall's line up to this wide is a door (0 = off)")
          .number("max_corner_gap", &O::max_corner_gap, 0.0, 20.0, "m",
                  "... up to this wide when the wall met runs across the line (a door beside a corner)")
          .flag("refit_wall_direction", &O::refit_wall_direction,
                "refit a wall end's direction on four radii of the wall (for gaps of metres)")
          .number("min_wall_gap", &O::min_wall_gap, 0.0, 20.0, "m", "... and at least this wide")
          .number("wall_end_radius", &O::wall_end_radius, 0.05, 5.0, "m",
                  "the neighbourhood that tells a wall's end and its direction");
  return t;
}

const OptionTable<WallLayoutOptions>& wallLayoutOptionTable() {
  using O = WallLayoutOptions;
  static const auto t =
      OptionTable<O>()
          .number("min_length", &O::min_length, 0.01, 100.0, "m", "shorter outline edges are no wall segment")
          .number("simplify_tolerance", &O::simplify_tolerance, 0.01, 2.0, "m",
                  "Douglas-Peucker tolerance of the walls' outlines")
          .number("association_distance", &O::association_distance, 0.0, 2.0, "m",
                  "a new edge this near a kept segment's line (both ends) runs along it")
          .number("association_angle", &O::association_angle, 0.0, 1.5, "rad", "... at most this far off its direction")
          .number("association_gap", &O::association_gap, 0.0, 10.0, "m",
                  "... and overlapping it or at most this beyond its end");
  return t;
}

const OptionTable<FrontierOptions>& frontierOptionTable() {
  using O = FrontierOptions;
  static const auto t =
      OptionTable<O>()
          .number("min_length", &O::min_length, 0.0, 100.0, "m", "shorter frontier pieces are dropped")
          .number("split_length", &O::split_length, 0.1, 100.0, "m",
                  "longer pieces are split (one exploration target each)")
          .number("min_unknown_width", &O::min_unknown_width, 0.0, 10.0, "m",
                  "narrower unknown pockets (shadows of pillars and furniture) are no frontier")
          .number("min_pocket_area", &O::min_pocket_area, 0.0, 1000.0, "m²",
                  "an enclosed unknown pocket smaller than this gives no frontier")
          .flag("near_only", &O::near_only,
                "free space and obstacles seen only from beyond occupancy.near_range are still to be explored (object "
                "search)")
          .flag("close_unseen_wall_gaps", &O::close_unseen_wall_gaps,
                "unknown gaps along a wall's line (behind furniture against it) count as wall for the frontiers")
          .flag("obstacle_insides_known", &O::obstacle_insides_known,
                "unknown cells inside the obstacle layer's polygons (the inside of a counter) give no frontier");
  return t;
}

const OptionTable<ObstacleLayerOptions>& obstacleLayerOptionTable() {
  using O = ObstacleLayerOptions;
  static const auto t =
      OptionTable<O>()
          .number("merge_tolerance", &O::merge_tolerance, 0.0, 1.0, "m",
                  "a footprint this close to an obstacle held adds nothing")
          .number("simplify_tolerance", &O::simplify_tolerance, 0.0, 0.5, "m",
                  "Douglas-Peucker tolerance of a fused outline")
          .number("min_area", &O::min_area, 0.0, 10.0, "m²", "smaller footprints and pieces are dropped")
          .number("wall_distance", &O::wall_distance, 0.0, 2.0, "m",
                  "a footprint with every vertex this near an occupied wall cell is wall residue, no obstacle")
          .number("prune_margin", &O::prune_margin, 0.0, 2.0, "m",
                  "the scan's free space is shortened by this before it cuts obstacles")
          .number("prune_range", &O::prune_range, 0.1, 100.0, "m", "free space is trusted up to this range")
          .number("prune_min_range", &O::prune_min_range, 0.0, 100.0, "m",
                  "obstacles nearer the sensor are not pruned (low ones may lie under every beam)")
          .integer("prune_bins", &O::prune_bins, 8, 100000, "azimuth bins of the scan's free space")
          .integer("prune_every", &O::prune_every, 1, 1000, "prune on every N-th scan")
          .number("confirm_time", &O::confirm_time, 0.0, 60.0, "s",
                  "a footprint joins the layer when one of a scan this to twice this long ago lies where it lies "
                  "(what stands still, not someone walking by); 0: at once");
  return t;
}

const OptionTable<MapperOptions>& mapperOptionTable() {
  using O = MapperOptions;
  static const auto t =
      OptionTable<O>()
          .integer("layout_every", &O::layout_every, 1, 1000, "the room layout and frontiers run every N-th scan")
          .number("self_mask_margin", &O::self_mask_margin, 0.0, 2.0, "m",
                  "returns this near the held load are masked out")
          .number("body_mask_margin", &O::body_mask_margin, 0.0, 2.0, "m",
                  "returns this near the robot's body are masked out (small: obstacles that close must be seen)")
          .number("complete_area_change", &O::complete_area_change, 0.0, 1.0, "",
                  "a room with no frontier whose area changed less than this share is frozen")
          .number("complete_unknown_edge", &O::complete_unknown_edge, 0.0, 1.0, "",
                  "... and at most this share of its cells border unknown space larger than furniture")
          .number("complete_min_area", &O::complete_min_area, 0.0, 1e4, "m²",
                  "... and it is at least this large (smaller pieces are often fragments of a partly seen room)")
          .integer("layout_coarsening", &O::layout_coarsening, 1, 8,
                   "the layout segments a grid this many times coarser than the walls layer (1: the layer itself)")
          .flag("layout_thread", &O::layout_thread,
                "the layout runs on a worker thread on a copy of the grids, applied layout_lag scans later")
          .integer("layout_lag", &O::layout_lag, 1, 100,
                   "with layout_thread: the layout comes into the map this many scans after the scan that started it")
          .integer("latency_periods", &O::latency_periods, 0, 10,
                   "the executive integrates a scan this many control periods after it arrives (0: at once)")
          .flag("prepare_thread", &O::prepare_thread,
                "with latency_periods >= 1: segment the next scan on a second core meanwhile (the same map)");
  return t;
}

const OptionTable<LocalizationOptions>& localizationOptionTable() {
  using O = LocalizationOptions;
  static const auto t =
      OptionTable<O>()
          .flag("enabled", &O::enabled, "match scans against the walls layer and correct the odometry's drift")
          .integer("every", &O::every, 1, 1000, "match every N-th scan")
          .integer("min_map_scans", &O::min_map_scans, 1, 100000,
                   "the map needs this many scans before the first match")
          .number("gain", &O::gain, 0.01, 1.0, "", "of the offset two agreeing matches found, applied")
          .number("min_offset", &O::min_offset, 0.0, 1.0, "m",
                  "a match's offset smaller than this and min_offset_deg is noise, not applied")
          .number("min_offset_deg", &O::min_offset_deg, 0.0, 10.0, "°", "(with min_offset)")
          .number("search_xy", &O::search_xy, 0.05, 3.0, "m", "the search's half-width around the odometry's pose")
          .number("search_yaw_deg", &O::search_yaw_deg, 0.25, 30.0, "°", "the search's half-width in heading")
          .number("sigma", &O::sigma, 0.02, 1.0, "m", "the likelihood field's fall-off from a wall")
          .number("min_inliers", &O::min_inliers, 0.0, 1.0, "",
                  "a match needs this share of its wall-height returns near a wall")
          .flag("track", &O::track, "fit every scan to the wall distributions between the matches (when enabled)")
          .number("ndt_resolution", &O::ndt_resolution, 0.05, 2.0, "m", "the tracking's wall distributions' cell size")
          .number("ndt_wall_gate", &O::ndt_wall_gate, 0.0, 1.0, "m",
                  "a return this near a wall of the walls layer goes into the tracking's map")
          .integer("lost_scans", &O::lost_scans, 1, 1000,
                   "refused tracking fits in a row that count as the tracking lost")
          .number("track_gain", &O::track_gain, 0.01, 1.0, "", "of a refined scan's offset, applied")
          .number("track_prior", &O::track_prior, 1e-4, 1.0, "m",
                  "the odometry's step's spread against which a fit's direction is weighed")
          .number("track_new_ground", &O::track_new_ground, 0.0, 1.0, "",
                  "a scan with less than this share of its wall returns within 1 m of the tracking's map is new "
                  "ground: tracked on from the pose held, and added (0 = off)")
          .number("track_max_step", &O::track_max_step, 0.0, 1.0, "m",
                  "a refined scan's offset beyond this is a wrong fit: refused")
          .number("track_max_step_deg", &O::track_max_step_deg, 0.0, 10.0, "°", "(with track_max_step)")
          .number("max_drift", &O::max_drift, 0.0, 1.0, "",
                  "a correction beyond this share of the distance driven since the last fix (and the odometry's "
                  "jumps) is a wrong match: refused")
          .number("max_yaw_drift_deg", &O::max_yaw_drift_deg, 0.0, 360.0, "°/min", "(with max_drift) in heading")
          .flag("dock_marker", &O::dock_marker,
                "while enabled: the dock's marker, when the camera sees it, fixes the pose (the dock's is known)")
          .number("dock_gain", &O::dock_gain, 0.01, 1.0, "", "of the way to a sighting's pose, applied per sighting")
          .number("dock_max_offset", &O::dock_max_offset, 0.0, 100.0, "m",
                  "a sighting that puts the robot farther than this from the mission's pose is refused")
          .integer("dock_jump_after", &O::dock_jump_after, 0, 100000,
                   "... but this many such sightings in a row that agree on the pose make it jump there (0: never)")
          .number(
              "dock_jump_agree", &O::dock_jump_agree, 0.01, 5.0, "m",
              "agree: each puts the dock, in the odometry's frame, within this (and 7°) of the mean of those before")
          .number("field_radius", &O::field_radius, 1.0, 100.0, "m",
                  "the likelihood field is built this far around the robot")
          .number("realign_xy", &O::realign_xy, 0.05, 5.0, "m",
                  "after the odometry restarted: the first scans are matched this far around the journal's pose")
          .number("realign_yaw_deg", &O::realign_yaw_deg, 0.25, 45.0, "°", "(with realign_xy) and this far in heading")
          .integer("realign_scans", &O::realign_scans, 1, 10000,
                   "after the odometry restarted: scans to fix the pose in before the mission gives up")
          .flag("realign_global", &O::realign_global,
                "after the odometry restarted and no fix near the journal's pose: search the whole map")
          .number("realign_global_ratio", &O::realign_global_ratio, 0.0, 1.0, "",
                  "the whole map's best pose is taken only when no pose far from it scores more than this of it")
          .number("realign_global_separation", &O::realign_global_separation, 0.1, 100.0, "m",
                  "(with realign_global_ratio) that far")
          .number("realign_jump", &O::realign_jump, 0.0, 1000.0, "m",
                  "an odometry that jumps more than this in one control period (beyond what the base can drive) is "
                  "re-aligned with the map as after a restart (0 = never)")
          .number("realign_jump_deg", &O::realign_jump_deg, 0.0, 180.0, "°",
                  "(with realign_jump) or turns more than this");
  return t;
}

const OptionTable<WorldModelOptions>& worldModelOptionTable() {
  using O = WorldModelOptions;
  static const auto t =
      OptionTable<O>()
          .section<GroundCeilingOptions>(
              "ground_ceiling", [](O& o) -> GroundCeilingOptions& { return o.segmentation.ground_ceiling; },
              groundCeilingOptionTable(), "Alg. 1, Eq. 1")
          .section<WallSeparatorOptions>(
              "wall_separator", [](O& o) -> WallSeparatorOptions& { return o.segmentation.wall_separator; },
              wallSeparatorOptionTable(), "Sec. III-A.2, Eqs. 2-3")
          .section<CloudSegmenterOptions>(
              "segmentation", [](O& o) -> CloudSegmenterOptions& { return o.segmentation; },
              OptionTable<CloudSegmenterOptions>().flag(
                  "kdtree_membership", &CloudSegmenterOptions::kdtree_membership,
                  "wall membership by the paper's KD-tree instead of the raster lookup"),
              "the segmenter as a whole")
          .section<ObjectProposalOptions>(
              "proposals", [](O& o) -> ObjectProposalOptions& { return o.proposals; }, objectProposalOptionTable(),
              "Sec. III-C, Eq. 4")
          .section<OccupancyOptions>(
              "occupancy", [](O& o) -> OccupancyOptions& { return o.occupancy; }, occupancyOptionTable(),
              "OctoMap behind the 2D map M_o")
          .section<RoomSegmentationOptions>(
              "rooms", [](O& o) -> RoomSegmentationOptions& { return o.rooms; }, roomSegmentationOptionTable(),
              "room segmentation (Sec. III-B; docs/rooms.md)")
          .section<WallLayoutOptions>(
              "wall_layout", [](O& o) -> WallLayoutOptions& { return o.wall_layout; }, wallLayoutOptionTable(),
              "wall line segments of the layout (Sec. III-B, M_layout^wall)")
          .section<FrontierOptions>(
              "frontiers", [](O& o) -> FrontierOptions& { return o.frontiers; }, frontierOptionTable(),
              "frontier pieces (Sec. IV-A.1)")
          .section<ObstacleLayerOptions>(
              "obstacles", [](O& o) -> ObstacleLayerOptions& { return o.obstacles; }, obstacleLayerOptionTable(),
              "the global polygonal obstacle layer")
          .section<MapperOptions>(
              "mapper", [](O& o) -> MapperOptions& { return o.mapper; }, mapperOptionTable(), "the hybrid mapper")
          .section<LocalizationOptions>(
              "localization", [](O& o) -> LocalizationOptions& { return o.localization; }, localizationOptionTable(),
              "scan-to-map matching against the odometry's drift");
  return t;
}

bool GroundCeilingOptions::isValid(std::string* why) const { return groundCeilingOptionTable().check(*this, why); }
bool WallSeparatorOptions::isValid(std::string* why) const { return wallSeparatorOptionTable().check(*this, why); }
bool ObjectProposalOptions::isValid(std::string* why) const { return objectProposalOptionTable().check(*this, why); }
bool OccupancyOptions::isValid(std::string* why) const { return occupancyOptionTable().check(*this, why); }
bool FrontierOptions::isValid(std::string* why) const { return frontierOptionTable().check(*this, why); }
bool MapperOptions::isValid(std::string* why) const { return mapperOptionTable().check(*this, why); }
bool LocalizationOptions::isValid(std::string* why) const { return localizationOptionTable().check(*this, why); }
bool ObstacleLayerOptions::isValid(std::string* why) const { return obstacleLayerOptionTable().check(*this, why); }
bool CloudSegmenterOptions::isValid(std::string* why) const {
  return ground_ceiling.isValid(why) && wall_separator.isValid(why);
}
bool WorldModelOptions::isValid(std::string* why) const { return worldModelOptionTable().check(*this, why); }

WorldModelOptions loadWorldModelOptions(const YamlNode& section) {
  WorldModelOptions o;
  worldModelOptionTable().read(section, &o);
  return o;
}

}  // namespace trolleybot::world_model
