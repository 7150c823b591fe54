#pragma once
/// Options of the hybrid-map stages (paper Sec. III, Table I). Plain structs
/// with the paper's values as defaults; each is declared once, in an
/// OptionTable (options.cpp) from which the YAML reader, isValid() and the
/// documented defaults follow. The algorithms never read YAML themselves.

#include <cmath>
#include <string>
#include "world_model/room_layout.h"
#include "world_model/room_segmentation.h"

#include "common/option_table.h"

namespace trolleybot::world_model {

/// Alg. 1: ground and ceiling labelling on the range image.
struct GroundCeilingOptions {
  double theta_thresh = 6.0 * M_PI / 180.0;  ///< [rad] tilt threshold θ_thresh (Eq. 1)
  double h_thresh = 0.5;                     ///< [m] max floor/ceiling height change h_thresh (Eq. 1)
  int min_cluster_points = 30;               ///< clusters with fewer points are dropped
  /// [m] rms residual of the line fit behind M_θ above which a pixel's window
  /// spans two surfaces (not flat); about the range noise σ (the rms of a
  /// line through noisy points of one plane stays below σ).
  double max_fit_residual = 0.01;
  bool isValid(std::string* why) const;
};

/// Sec. III-A.2: walls vs non-architectural components.
struct WallSeparatorOptions {
  double lambda1 = 0.8;   ///< P_contour: h > λ1·h_ceiling (Eq. 2)
  double d_thresh = 1.0;  ///< [m] range jump that marks an occluder (Eq. 3)
  double layer_height =
      1.0;  ///< [m] height of one polar-scan layer (thin layers are patchy: one row crosses them only here and there)
  double image_resolution = 0.05;  ///< [m/px] of the wall projection image
  double robot_size = 0.3;         ///< [m] dilation of the wall projection (robot size)
  /// [m] widest stretch the polar scan removes as an occluder (pillars, tall
  /// furniture); wider ones are walls seen between two openings. Not in the
  /// paper, which does not bound the stretch.
  double max_occluder_width = 2.0;
  /// Also run the polar scan of Eq. 3 on every beam row of P_contour, not
  /// only on the height layers' nearest points (see CloudSegmenter).
  bool row_polar_scan = true;
  /// [m] distance tolerance of the column check after the polygon test: a
  /// point of P_env inside a wall polygon stays a wall point only if, going
  /// down its column from a P_contour point, the distance stayed within this
  /// of that point's (nearer things in between are occluders); otherwise it
  /// stands in front of or under the wall and goes to P_non_arch. Columns
  /// without P_contour keep the polygon's answer (0 disables; not in the paper).
  double wall_depth_margin = 0.1;
  bool isValid(std::string* why) const;
};

/// Sec. III-C, Eq. 4: which non-architectural polygons are trolley proposals.
struct ObjectProposalOptions {
  double s_lower = 0.25, s_upper = 0.5;   ///< [m²] footprint area s_thresh
  double v_lower = 0.25, v_upper = 0.5;   ///< [m³] convex-hull volume v_thresh
  double i1_lower = 1.0, i1_upper = 1.5;  ///< I_max / I_mid, I_thresh1
  double i2_lower = 1.0, i2_upper = 1.5;  ///< I_mid / I_min, I_thresh2
  // Clustering of P_non_arch into objects (not in the paper's Table I).
  double resolution = 0.05;  ///< [m/px] of the floor projection
  double cluster_gap =
      0.3;  ///< [m] gaps up to this are closed (a trolley seen from 4 m, beams 0.1 m apart, is one object)
  int min_cluster_points = 20;  ///< smaller clusters are noise, neither proposal nor obstacle
  /// [m] points of P_non_arch lower than this are floor residue (the foot of
  /// a wall, floor pixels the segmentation left) and join no cluster: one of
  /// them beside a trolley widens its hull beyond s_thresh.
  double min_height = 0.05;
  /// [m] higher points join no cluster either: a stray ceiling or lamp
  /// return above a trolley would swell its hull volume beyond v_thresh.
  double max_height = 2.0;
  bool isValid(std::string* why) const;
};

/// The occupancy layer (OccupancyMap): OctoMap voxels and the robot's band.
struct OccupancyOptions {
  double resolution = 0.1;  ///< [m] voxel and grid cell size
  double band_low = 0.1;    ///< [m] occupied voxels between band_low and band_high block the robot
  double band_high = 1.2;   ///< [m] (above the floor; the base and a held trolley are below 1 m)
  double max_range = 10.0;  ///< [m] longer beams are cut here (free up to it, no endpoint)
  /// [m] cells seen within this of the sensor are seen "near": close enough
  /// for a trolley on them to become a proposal (the frontiers of an object
  /// search, FrontierOptions::near_only).
  double near_range = 4.0;
  /// [m] (2D layers) a beam passing over a cell more than this above the
  /// highest band return the cell ever had gives it no miss: it passed above
  /// the obstacle there (a table's top, seen from a 1 m LiDAR, was speckled
  /// free by the beams over it to the far wall). A cell never hit gets no
  /// miss from a beam more than this above the sensor: rising, it passed
  /// over anything lower (the inside of a 1.1 m check-in island, seen only
  /// over its sides, was free; with its sides speckled free the same way, a
  /// frontier no robot could see).
  double pass_over_margin = 0.03;
  /// [s] a band cell that turned occupied where the layer held it free
  /// (someone walked there, a trolley was moved or put down, a door closed)
  /// and has had no hit for this long is forgotten: free again until a beam
  /// hits it. What the LiDAR still sees keeps its hits; what it cannot see
  /// (beyond max_range, in a held load's shadow) is otherwise held for ever:
  /// the people of office seed 1 walled a robot in after they had gone.
  /// The walls layer keeps it (layout, frontiers). 0: never forgotten.
  double forget_moved_after = 20.0;
  bool isValid(std::string* why) const;
};

/// The cloud segmentation as a whole (CloudSegmenter).
struct CloudSegmenterOptions {
  GroundCeilingOptions ground_ceiling;
  WallSeparatorOptions wall_separator;
  /// Membership of P_env in the wall polygons: the paper's KD-tree over the
  /// projected points narrowed by each polygon's circumcircle, or a lookup in
  /// the rasterised polygons (same result up to the raster, faster).
  bool kdtree_membership = false;
  bool isValid(std::string* why) const;
};

/// Frontiers from the map (paper Sec. IV-A.1; HybridMapper).
struct FrontierOptions {
  double min_length = 0.5;    ///< [m] shorter frontier pieces are dropped
  double split_length = 2.0;  ///< [m] longer pieces are split (one exploration target each)
  /// [m] unknown pockets narrower than this (the shadows of pillars and
  /// furniture, a cell missed in a wall) are no frontier: the unknown space
  /// behind a frontier must hold a disc of this diameter.
  double min_unknown_width = 0.6;
  /// [m²] an unknown pocket enclosed by known cells (not reaching the
  /// outside of the map) gives frontiers only when it is at least this
  /// large: the part of a room seen only from its door, yes; the shadow
  /// behind a cabinet, no.
  double min_pocket_area = 1.0;
  /// Object search: free space seen only from farther than
  /// occupancy.near_range counts as unexplored (a trolley there would not
  /// have been proposed), and so do obstacles (band, not walls) with no
  /// return from within that range (a trolley seen from afar fails Eq. 4 and
  /// is an obstacle), so frontiers also lie between near-seen and far-seen
  /// space. False: the paper's frontiers (known vs unknown).
  bool near_only = true;
  /// The unseen parts of walls (unseenWallGaps on the walls layer: a gap in
  /// a straight wall's line, up to rooms.max_wall_gap, running through
  /// unknown cells) count as wall: the shadow behind furniture standing
  /// against a wall no longer reaches the unknown outside through it, and is
  /// a frontier only as a pocket of min_pocket_area. Off by default until
  /// the mission's acceptance runs are repeated with it (docs/rooms.md).
  bool close_unseen_wall_gaps = false;
  /// Unknown cells inside a polygon of the obstacle layer are the inside of
  /// a solid thing, not space to explore: a check-in counter taller than the
  /// LiDAR is never seen into, and beams grazing its face clear cells of it
  /// (the face cell also holds free floor before the face), so the unknown
  /// inside met the free floor through the gaps and gave frontiers on the
  /// face that no view could close (the robot came back to the same faces
  /// again and again). Cells seen only from far
  /// stay unexplored (near_only): a trolley seen from afar is an obstacle
  /// too.
  bool obstacle_insides_known = true;
  bool isValid(std::string* why) const;
};

/// The global polygonal obstacle layer (ObstacleLayer).
struct ObstacleLayerOptions {
  double merge_tolerance = 0.05;     ///< [m] a footprint this close to an obstacle held adds nothing
  double simplify_tolerance = 0.02;  ///< [m] Douglas–Peucker tolerance of a fused outline
  double min_area = 0.005;           ///< [m²] smaller footprints and pieces are dropped
  double wall_distance = 0.15;       ///< [m] a footprint with every vertex this near a wall is wall residue
  double prune_margin = 0.15;        ///< [m] the scan's free space is shortened by this before cutting
  double prune_range = 10.0;         ///< [m] free space is trusted up to this range (the LiDAR's)
  double prune_min_range = 0.8;  ///< [m] obstacles nearer the sensor are not pruned (low ones may be under every beam)
  int prune_bins = 720;          ///< azimuth bins of the scan's free space
  int prune_every = 5;           ///< prune on every N-th scan
  /// [s] a scan's footprint joins the layer only when a footprint of a scan
  /// between this and twice this long ago lies where it lies (bounding
  /// boxes overlapping by at least a third of the smaller): what stands
  /// still, not someone walking by (at 1 m/s a person is a body length on
  /// in half a second). The band layer maps everything at once. 0: every
  /// footprint joins at once.
  double confirm_time = 1.0;
  bool isValid(std::string* why) const;
};

/// The hybrid mapper as a whole (HybridMapper).
struct MapperOptions {
  int layout_every = 10;  ///< the room layout (and the frontiers) is updated every N-th scan
  /// [m] returns within this of the load the robot holds are masked out of
  /// every scan before mapping.
  double self_mask_margin = 0.15;
  /// [m] ... of the robot's own body (small: an obstacle that close must be seen).
  double body_mask_margin = 0.03;
  /// A room is complete (its id and cells frozen) when no frontier lies in
  /// it and its area changed by less than this share over the last layout update.
  double complete_area_change = 0.02;
  /// ... and at most this share of its cells border unknown space that is
  /// no furniture's shadow (an unknown piece larger than furniture, see
  /// RoomSegmentationOptions): "fully seen" (issue #12: >= 98 % known). A
  /// room cut by a long shadow is not complete until the shadow is seen.
  double complete_unknown_edge = 0.02;
  /// [m²] ... and it is at least this large: a piece barely the smallest
  /// room's size is more often a fragment of a room still partly seen (cut
  /// off by its shadows) than a room, and a frozen fragment stays forever.
  double complete_min_area = 6.0;
  /// The layout segments a grid this many times coarser than the walls
  /// layer (segmentRoomsCoarse): 1 segments the layer itself.
  int layout_coarsening = 1;
  /// The layout update (segmentation, ids, polygons, frontiers: 40–70 ms on
  /// a whole terminal) runs on a worker thread on a copy of the grids, and
  /// comes into the map `layout_lag` scans after the scan that started it —
  /// a fixed number of scans, so the map stays a function of the scans. The
  /// scan that starts it only copies the grids; the one that applies it
  /// waits if the worker is not done. False: on the scan itself.
  bool layout_thread = true;
  int layout_lag = 5;  ///< [scans] (0.5 s at the LiDAR's 10 Hz)
  /// The executive integrates a scan this many control periods after it
  /// arrives (0: in the same period). With 1 or more, the part of the
  /// update that reads no map (HybridMapper::prepare: masking, segmentation,
  /// objects) can run on a second core meanwhile (`prepare_thread`); the
  /// map is the same either way, as it lags by whole periods, never by
  /// however long a thread took. The default, 2 periods at 20 Hz, maps a
  /// scan when the next one arrives (0.1 s; a real mapper lags too): its
  /// preparation overlaps a whole scan interval of control (1 period
  /// overlaps little: the period after a scan holds little of the loop's
  /// work). The preparation runs on the mission loop's workers
  /// (docs/mission_loop.md).
  int latency_periods = 2;
  bool prepare_thread = true;  ///< prepare on a worker thread (only with latency_periods >= 1)
  bool isValid(std::string* why) const;
};

/// Scan-to-map localisation (ScanMatcher, docs/RELIABILITY.md "Drift"):
/// the executive matches every `every`-th scan against the walls layer and,
/// when two matches in a row find the same offset beyond the dead band
/// (min_offset, min_offset_deg), corrects the odometry by `gain` of it. Off by
/// default: against the 0.1 m walls layer a perfect odometry is moved too
/// (17 corrections of up to 0.22 m in a 700 s office mission); on for an
/// odometry that drifts (a robot's LiDAR-inertial odometry over hours).
struct LocalizationOptions {
  bool enabled = false;
  int every = 5;           ///< [scans] match every N-th scan (2 Hz at the LiDAR's 10 Hz)
  int min_map_scans = 20;  ///< the map needs this many scans before the first match
  double gain = 1.0;       ///< of the offset two agreeing matches found, applied
  /// [m] and [°]: a match's offset smaller than both is within what a
  /// match against a 0.1 m walls layer is off by with a perfect odometry
  /// (the layer's cells put each wall up to half a cell off: 5 cm, 0.75°
  /// in tests/nodes/localizer_test.cpp): not applied.
  double min_offset = 0.1;
  double min_offset_deg = 1.0;
  double search_xy = 0.5;       ///< [m] the search's half-width around the odometry's pose
  double search_yaw_deg = 3.0;  ///< [°]
  double sigma = 0.1;           ///< [m] the likelihood field's fall-off
  double min_inliers = 0.45;    ///< of the wall-height returns, near a wall at the match
  /// Tracking between the matches: every scan is fitted to the localiser's
  /// own map of the walls (world_model::NdtMap, the returns that lay on the
  /// walls layer, as normal distributions) by Gauss-Newton, and track_gain
  /// of its offset applied, no dead band: the odometry's drift is taken out
  /// scan by scan, before it is mapped. A step beyond track_max_step or
  /// track_max_step_deg is a wrong fit, not drift: refused.
  bool track = true;
  double ndt_resolution = 0.3;  ///< [m] its cells
  /// After this many refused fits in a row the tracking counts as lost
  /// (summary.json's track_lost); from the first refused fit until a
  /// correlative match (every `every` scans, above) confirms or moves the
  /// pose, nothing goes into the tracking's map.
  int lost_scans = 5;
  double ndt_wall_gate = 0.1;  ///< [m] a return this near a wall cell of the walls layer goes into it
  double track_gain = 0.5;
  /// [m] the odometry's own step's spread: a fit's offset is taken in each
  /// of its eigen-directions by λ / (λ + 1/track_prior²) (λ its
  /// information there), so a direction the scan barely fixes follows the
  /// odometry.
  double track_prior = 0.005;
  /// New ground: a scan whose wall returns lie mostly (all but this share)
  /// more than 1 m from any distribution of the tracking's map is not a bad
  /// fit but a place that map does not hold yet. The tracking goes on from
  /// the pose held (not a fix: the drift budget keeps growing) and adds the
  /// scan, instead of staying lost until a correlative correction (without
  /// this, a loss in a large building lasted until the end: the map never
  /// grew past where it was lost). 0: off.
  double track_new_ground = 0.3;
  double track_max_step = 0.1;      ///< [m]
  double track_max_step_deg = 1.0;  ///< [°]
  /// What the odometry can have drifted since the pose was last fixed (a
  /// fit the tracking applied, a correction applied): max_drift of the
  /// distance driven since, max_yaw_drift_deg a minute, and every jump of
  /// the odometry itself (a step between two scans no base can drive). A
  /// correlative correction or a tracking jump beyond that budget (plus
  /// min_offset) is a wrong match — a hall of look-alike islands, a
  /// corridor's repeated doors — and refused.
  double max_drift = 0.03;
  double max_yaw_drift_deg = 1.5;  ///< [° a minute]
  /// The dock's marker (a fiducial over the dock, hw::Robot::dockSighting):
  /// while `enabled`, each sighting moves the correction by dock_gain of the
  /// way to the pose it gives (the dock's pose in the map is the
  /// operator's), and fixes the pose (the drift budget starts again). A
  /// sighting that puts the robot more than dock_max_offset from where the
  /// mission holds it is refused: a wrong detection, one frame. But
  /// dock_jump_after such sightings in a row that agree (each puts the dock,
  /// in the odometry's frame, within dock_jump_agree and 7° of the mean of
  /// those before it) are the marker, and the pose the mission holds is
  /// lost: the last of them makes the pose jump to the one their mean gives.
  /// The map about the dock was built at the start, from a pose the dock
  /// fixed; without the jump a pose that had drifted 10 m off released
  /// trolleys beside the dock again and again (terminal seed 4, stop 53).
  /// 0: never. (A second marker of the same id, seen steadily, would make
  /// it jump: one dock, one marker.)
  bool dock_marker = true;
  double dock_gain = 0.1;
  double dock_max_offset = 6.0;  ///< [m]
  int dock_jump_after = 20;
  double dock_jump_agree = 0.3;  ///< [m]
  /// [m] the likelihood field is built this far around the robot (the
  /// LiDAR's reach and the search's).
  double field_radius = 14.0;
  /// Re-alignment after the odometry restarted (run --resume
  /// --odometry-restarted; on a robot, a restarted FAST-LIO starts at
  /// identity): the first scans are matched around the pose the journal
  /// last held, this wide, whether `enabled` or not; the robot stays where
  /// it is until one match fixes both directions, and the mission gives up
  /// when `realign_scans` scans did not.
  double realign_xy = 1.0;        ///< [m]
  double realign_yaw_deg = 15.0;  ///< [°]
  int realign_scans = 20;
  /// When that window does not hold the robot (it was pushed while the
  /// process was down): the whole map is searched (ScanMatcher::
  /// matchGlobally), and its best pose is taken only when no pose at least
  /// realign_global_separation from it scores more than
  /// realign_global_ratio of it (a symmetric building is refused, not guessed).
  bool realign_global = true;
  double realign_global_ratio = 0.9;
  double realign_global_separation = 2.0;  ///< [m]
  /// An odometry that jumps (a LiDAR odometry's relocalisation) by more
  /// than this in one control period, beyond what the base can drive in it,
  /// is re-aligned as after a restart: the prior is the mission's pose of
  /// the period before. Smaller jumps are the tracking's (its window is
  /// search_xy). 0: never (the jump is believed).
  double realign_jump = 1.0;       ///< [m]
  double realign_jump_deg = 10.0;  ///< [°]
  bool isValid(std::string* why) const;
};

struct WorldModelOptions {
  CloudSegmenterOptions segmentation;  ///< its sections sit directly under world_model: in params.yaml
  ObjectProposalOptions proposals;
  OccupancyOptions occupancy;
  RoomSegmentationOptions rooms;
  WallLayoutOptions wall_layout;
  FrontierOptions frontiers;
  ObstacleLayerOptions obstacles;
  MapperOptions mapper;
  LocalizationOptions localization;
  bool isValid(std::string* why) const;
};

/// The declarations behind each options struct.
const OptionTable<GroundCeilingOptions>& groundCeilingOptionTable();
const OptionTable<WallSeparatorOptions>& wallSeparatorOptionTable();
const OptionTable<ObjectProposalOptions>& objectProposalOptionTable();
const OptionTable<OccupancyOptions>& occupancyOptionTable();
const OptionTable<WorldModelOptions>& worldModelOptionTable();
/// The tables RoomSegmentationOptions::isValid and WallLayoutOptions::isValid check with.
const OptionTable<RoomSegmentationOptions>& roomSegmentationOptionTable();
const OptionTable<WallLayoutOptions>& wallLayoutOptionTable();

/// Fills the options from the `world_model` section of params.yaml; unknown
/// keys and out-of-range values throw InputError naming the key.
WorldModelOptions loadWorldModelOptions(const YamlNode& section);

}  // namespace trolleybot::world_model
