# trolleybot parameters. Defaults follow the paper (Gao et al., Table I and
# Sec. V); every key is checked on load: an unknown key or an out-of-range
# value stops the program with the file, line and key. Override one value per
# run with `--set section.key=value` (e.g. --set world_model.wall_separator.lambda1=0.85).
# Written by `trolleybot params` from the options' declarations; edit a copy
# and pass it with --params FILE.

robot:                         # the robot's geometry, limits and mounts (simulator, planners, controller)
  base:                        # kinematic bicycle
    wheelbase: 0.8             # [m] kinematic bicycle
    max_steer_deg: 34.4        # steering angle limit
    max_steer_rate_deg: 86.0   # per second
    max_speed: 1.5             # [m/s] paper Sec. V
    max_reverse_speed: 0.5     # [m/s]
    max_accel: 1.0             # [m/s²]
    max_decel: 2.0             # [m/s²]
    rear_overhang: 0.25        # [m] behind the rear axle
    front_overhang: 0.95       # [m] ahead of the rear axle
    width: 0.6                 # [m]
    body_height: 1.0           # [m] solids lower than this collide
  lidar:                       # where the LiDAR sits
    mount_x: 0.3               # [m] ahead of the rear axle
    mount_height: 1.0          # [m] above the floor
  camera:                      # confirms trolleys
    horizontal_fov_deg: 70.0
    range: 5.0                 # [m] d_range of Eq. 6
    mount_height: 0.8          # [m]
  gripper:
    offset: 0.95               # [m] ahead of the rear axle
    position_tolerance: 0.15   # [m] gripper to handle
    heading_tolerance_deg: 10.0
    handle_to_centre: 0.4      # [m] a trolley's handle behind its centre
    load_length: 0.75          # [m] a held trolley reaches this far ahead of the gripper
    load_width: 0.6            # [m] a held trolley's width
    load_height: 0.95          # [m] a held trolley's height

world_model:
  ground_ceiling:              # Alg. 1, Eq. 1
    theta_thresh_deg: 6.0      # θ_thresh: tilt below which a pixel continues floor/ceiling
    h_thresh: 0.5              # [m] h_thresh: max height change within a floor/ceiling
    min_cluster_points: 30     # clusters with fewer points are dropped
    max_fit_residual: 0.01     # [m] line-fit rms above which a pixel is not on a flat surface (~ range noise σ)
  wall_separator:              # Sec. III-A.2, Eqs. 2-3
    lambda1: 0.8               # λ1: P_contour keeps points above λ1·h_ceiling
    d_thresh: 1.0              # [m] d_thresh: range jump that marks an occluder
    layer_height: 1.0          # [m] height of one polar-scan layer
    image_resolution: 0.05     # [m/px] wall projection image
    robot_size: 0.3            # [m] dilation of the wall projection
    max_occluder_width: 2.0    # [m] widest stretch removed as an occluder (not in the paper)
    row_polar_scan: true       # Eq. 3 also per beam row, not only per height layer (not in the paper)
    wall_depth_margin: 0.1     # [m] in a wall polygon but off the wall below its column's contour: non-arch (not in the paper; 0 = off)
  segmentation:                # the segmenter as a whole
    kdtree_membership: false   # wall membership by the paper's KD-tree instead of the raster lookup
  proposals:                   # Sec. III-C, Eq. 4
    s_thresh: [0.25, 0.5]      # [m²] footprint area
    v_thresh: [0.25, 0.5]      # [m³] convex-hull volume
    I_thresh1: [1.0, 1.5]      # I_max / I_mid
    I_thresh2: [1.0, 1.5]      # I_mid / I_min
    resolution: 0.05           # [m/px] floor projection of P_non_arch (not in the paper)
    cluster_gap: 0.3           # [m] P_non_arch gaps up to this are closed into one object (not in the paper)
    min_cluster_points: 20     # smaller clusters are noise (not in the paper)
    min_height: 0.05           # [m] lower points are floor residue and join no object (not in the paper)
    max_height: 2.0            # [m] higher points join no object either (not in the paper)
  occupancy:                   # OctoMap behind the 2D map M_o
    resolution: 0.1            # [m] voxel and cell size
    band: [0.1, 1.2]           # [m] occupied voxels in this height band block the robot
    max_range: 10.0            # [m] beams are cut here
    near_range: 4.0            # [m] cells seen within this are seen near (object search)
    pass_over_margin: 0.03     # [m] a beam this far above a cell's highest return passes over it: no miss
    forget_moved_after: 20.0   # [s] a band cell hit where it was free, then unhit this long, is free again (0: never)
  rooms:                       # room segmentation (Sec. III-B; docs/rooms.md)
    max_furniture_area: 4.0    # [m²] obstacle islands up to this are furniture (ignored for the partition)
    max_furniture_extent: 3.0  # [m] ... and no longer than this
    wall_piece_min_length: 1.0 # [m] an island at least this long (its box's diagonal) ... (0 = every furniture-sized island is furniture)
    wall_piece_max_thickness: 0.3 # [m] ... and at most this thick on average (area / length) is a piece of wall, not furniture
    min_core_area: 0.5         # [m²] smaller regions always merge where they meet
    min_room_area: 3.0         # [m²] smaller segments join a neighbour
    max_door_width: 2.0        # [m] wider narrowings are no door
    door_ratio: 0.7            # a narrowing is a door below this share of the smaller room's peak distance
    corridor_min_neighbours: 3 # the paper's rule: more neighbours than this make a corridor
    min_shared_border: 0.3     # [m] rooms are neighbours when their border is at least this long (0 = any touch)
    max_wall_gap: 5.5          # [m] a gap along a wall's line up to this wide is a door (0 = off)
    max_corner_gap: 3.5        # [m] ... up to this wide when the wall met runs across the line (a door beside a corner)
    refit_wall_direction: true # refit a wall end's direction on four radii of the wall (for gaps of metres)
    min_wall_gap: 0.3          # [m] ... and at least this wide
    wall_end_radius: 0.5       # [m] the neighbourhood that tells a wall's end and its direction
  wall_layout:                 # wall line segments of the layout (Sec. III-B, M_layout^wall)
    min_length: 0.5            # [m] shorter outline edges are no wall segment
    simplify_tolerance: 0.15   # [m] Douglas-Peucker tolerance of the walls' outlines
    association_distance: 0.2  # [m] a new edge this near a kept segment's line (both ends) runs along it
    association_angle: 0.2     # [rad] ... at most this far off its direction
    association_gap: 0.3       # [m] ... and overlapping it or at most this beyond its end
  frontiers:                   # frontier pieces (Sec. IV-A.1)
    min_length: 0.5            # [m] shorter frontier pieces are dropped
    split_length: 2.0          # [m] longer pieces are split (one exploration target each)
    min_unknown_width: 0.6     # [m] narrower unknown pockets (shadows of pillars and furniture) are no frontier
    min_pocket_area: 1.0       # [m²] an enclosed unknown pocket smaller than this gives no frontier
    near_only: true            # free space and obstacles seen only from beyond occupancy.near_range are still to be explored (object search)
    close_unseen_wall_gaps: false # unknown gaps along a wall's line (behind furniture against it) count as wall for the frontiers
    obstacle_insides_known: true # unknown cells inside the obstacle layer's polygons (the inside of a counter) give no frontier
  obstacles:                   # the global polygonal obstacle layer
    merge_tolerance: 0.05      # [m] a footprint this close to an obstacle held adds nothing
    simplify_tolerance: 0.02   # [m] Douglas-Peucker tolerance of a fused outline
    min_area: 0.005            # [m²] smaller footprints and pieces are dropped
    wall_distance: 0.15        # [m] a footprint with every vertex this near an occupied wall cell is wall residue, no obstacle
    prune_margin: 0.15         # [m] the scan's free space is shortened by this before it cuts obstacles
    prune_range: 10.0          # [m] free space is trusted up to this range
    prune_min_range: 0.8       # [m] obstacles nearer the sensor are not pruned (low ones may lie under every beam)
    prune_bins: 720            # azimuth bins of the scan's free space
    prune_every: 5             # prune on every N-th scan
    confirm_time: 1.0          # [s] a footprint joins the layer when one of a scan this to twice this long ago lies where it lies (what stands still, not someone walking by); 0: at once
  mapper:                      # the hybrid mapper
    layout_every: 10           # the room layout and frontiers run every N-th scan
    self_mask_margin: 0.15     # [m] returns this near the held load are masked out
    body_mask_margin: 0.03     # [m] returns this near the robot's body are masked out (small: obstacles that close must be seen)
    complete_area_change: 0.02 # a room with no frontier whose area changed less than this share is frozen
    complete_unknown_edge: 0.02 # ... and at most this share of its cells border unknown space larger than furniture
    complete_min_area: 6.0     # [m²] ... and it is at least this large (smaller pieces are often fragments of a partly seen room)
    layout_coarsening: 1       # the layout segments a grid this many times coarser than the walls layer (1: the layer itself)
    layout_thread: true        # the layout runs on a worker thread on a copy of the grids, applied layout_lag scans later
    layout_lag: 5              # with layout_thread: the layout comes into the map this many scans after the scan that started it
    latency_periods: 2         # the executive integrates a scan this many control periods after it arrives (0: at once)
    prepare_thread: true       # with latency_periods >= 1: segment the next scan on a second core meanwhile (the same map)
  localization:                # scan-to-map matching against the odometry's drift
    enabled: false             # match scans against the walls layer and correct the odometry's drift
    every: 5                   # match every N-th scan
    min_map_scans: 20          # the map needs this many scans before the first match
    gain: 1.0                  # of the offset two agreeing matches found, applied
    min_offset: 0.1            # [m] a match's offset smaller than this and min_offset_deg is noise, not applied
    min_offset_deg: 1.0        # [°] (with min_offset)
    search_xy: 0.5             # [m] the search's half-width around the odometry's pose
    search_yaw_deg: 3.0        # [°] the search's half-width in heading
    sigma: 0.1                 # [m] the likelihood field's fall-off from a wall
    min_inliers: 0.45          # a match needs this share of its wall-height returns near a wall
    track: true                # fit every scan to the wall distributions between the matches (when enabled)
    ndt_resolution: 0.3        # [m] the tracking's wall distributions' cell size
    ndt_wall_gate: 0.1         # [m] a return this near a wall of the walls layer goes into the tracking's map
    lost_scans: 5              # refused tracking fits in a row that count as the tracking lost
    track_gain: 0.5            # of a refined scan's offset, applied
    track_prior: 0.005         # [m] the odometry's step's spread against which a fit's direction is weighed
    track_new_ground: 0.3      # a scan with less than this share of its wall returns within 1 m of the tracking's map is new ground: tracked on from the pose held, and added (0 = off)
    track_max_step: 0.1        # [m] a refined scan's offset beyond this is a wrong fit: refused
    track_max_step_deg: 1.0    # [°] (with track_max_step)
    max_drift: 0.03            # a correction beyond this share of the distance driven since the last fix (and the odometry's jumps) is a wrong match: refused
    max_yaw_drift_deg: 1.5     # [°/min] (with max_drift) in heading
    dock_marker: true          # while enabled: the dock's marker, when the camera sees it, fixes the pose (the dock's is known)
    dock_gain: 0.1             # of the way to a sighting's pose, applied per sighting
    dock_max_offset: 6.0       # [m] a sighting that puts the robot farther than this from the mission's pose is refused
    dock_jump_after: 20        # ... but this many such sightings in a row that agree on the pose make it jump there (0: never)
    dock_jump_agree: 0.3       # [m] agree: each puts the dock, in the odometry's frame, within this (and 7°) of the mean of those before
    field_radius: 14.0         # [m] the likelihood field is built this far around the robot
    realign_xy: 1.0            # [m] after the odometry restarted: the first scans are matched this far around the journal's pose
    realign_yaw_deg: 15.0      # [°] (with realign_xy) and this far in heading
    realign_scans: 20          # after the odometry restarted: scans to fix the pose in before the mission gives up
    realign_global: true       # after the odometry restarted and no fix near the journal's pose: search the whole map
    realign_global_ratio: 0.9  # the whole map's best pose is taken only when no pose far from it scores more than this of it
    realign_global_separation: 2.0 # [m] (with realign_global_ratio) that far
    realign_jump: 1.0          # [m] an odometry that jumps more than this in one control period (beyond what the base can drive) is re-aligned with the map as after a restart (0 = never)
    realign_jump_deg: 10.0     # [°] (with realign_jump) or turns more than this

skills:
  targets:                     # Sec. IV-A
    lambda2: 0.8               # λ2: viewpoint at λ2·min(d_range, |c r|) from a proposal
    strategy: tsppc            # frontier target selection: tsppc (the paper's) or a baseline (docs/exploration.md)
    rooms_before_corridors: true # tsppc: frontiers in other rooms (T3) before those in corridors (T4); false: one group
    room_first: true           # tsppc: frontiers in the robot's room (T2) before every other frontier
    corridor_first: true       # tsppc: T2 also holds the robot's corridor's frontiers when it stands in one
    pocket_area: 0.0           # [m²] tsppc: frontiers beside an enclosed unknown pocket smaller than this come last (T5); 0 = off
    later_groups_in_tour: false # tsppc: the tour runs through every group; false: through the first group with a target only
    tour_horizon: 0.0          # [m] tsppc: the tour runs through the targets at most this much farther by path than the nearest; 0 = all
    first_leg_turn: 0.0        # tsppc: the robot's leg to a target also costs this times what a forward turn towards it adds; 0 = path length only
    later_legs_weight: 1.0     # tsppc: the tour's legs between targets count this much of their length, the robot's own leg all of it; 1 = the paper's TSP, 0 = the nearest target
    explore_lite:              # strategy explore_lite: m-explore's frontier cost
      potential_scale: 3.0     # weight of the distance
      gain_scale: 1.0          # weight of the frontier's size
      resolution: 0.05         # [m] the costmap resolution its costs are scaled with
      min_frontier_size: 0.75  # [m] shorter frontiers are ignored
      progress_timeout: 30.0   # [s] a goal the robot got no nearer to for this long is blacklisted
    fael:                      # strategy fael: the FAEL-style gain tour
      lambda: 0.1              # [1/s] λ of gain·exp(−λ·t), t the travel time to a viewpoint
      gain_range: 8.0          # [m] a viewpoint's gain counts unknown cells this near
      gain_rays: 72            # rays per viewpoint counting its gain
      two_opt_passes: 8        # 2-opt passes over the greedy tour
  selection:                   # what target selection considers and remembers, Sec. IV-A-C
    frontier_done_radius: 1.0  # [m] exploring is done when no frontier point is this near the target
    blacklist_radius: 1.0      # [m] targets this near one that failed are not selected again
    max_deferrals: 2           # a failed approach, grasp or return (or no path to its pre-grasp pose) puts the trolley off this often, then it is given up
    defer_time: 60.0           # [s] for this long
    drops_to_put_off: 3        # a proposal or trolley the selection finds no way to this often in a row is put off
    tsp_iterations: 300        # TSP-PC kicks per selection (no clock)
    max_frontier_targets: 60   # the nearest frontier pieces enter the TSP
    tour_through_unknown: false # the costs between targets may cross unknown cells (the robot's own leg stays in known space)
    goal_search_radius: 2.0    # [m] around a frontier point, where a goal pose is looked for
    frontier_retries: 1        # frontiers given up after failed navigations are tried again this often when nothing else is left
    max_frontier_visits: 3     # a frontier done this often at one place and back again is not selected again (0 = off)
  navigation:                  # re-planning, viewpoints
    replan_period: 1.0         # [s] the path is checked against the map this often
    max_replans: 4             # per navigation, before it fails
    block_horizon: 3.0         # [m] a block further along the path than this is checked again next period, not re-planned for yet (0 = the whole path)
    stall_time: 5.0            # [s] no progress this long while driving: re-plan (a straight move fails)
    viewpoint_range: 3.0       # [m] a frontier the robot could not drive to is looked at once from a viewpoint this near (0 = off)
    request_budget: 4.0        # Hybrid A* expansions one navigation request may spend over all its goal candidates, in planning.max_expansions; the candidates left are skipped (0 = no limit)
  safety:                      # the act stage's safety guard
    margin: 0.03               # [m] the safety check stops a command bringing the footprint this near a return
    stop_patience: 1.0         # [s] stopped by the safety check this long within twice this span: the navigation fails (the tree recovers)
    scan_timeout: 0.5          # [s] no LiDAR frame for this long: the robot stops until one arrives
    load_allowance: 0.02       # [m] a held load's outline, where the grasp put it, grown by this for the check (returns within it are the load's)
    fit_load: false            # the held load's pose fitted to its own returns once per grasp, after the base turned 10° (the returns that stayed put: a wall ahead moves in the base frame, the load does not)
  manipulation:                # inspecting, matching detections, approaching and grasping
    pre_grasp_distance: 1.0    # [m] the coarse approach stops this far behind the handle
    inspect_dwell: 1.0         # [s] a look at a proposal lasts this long
    trolley_match_distance: 0.8 # [m] a detection this near a known trolley is that trolley
    min_sightings: 3           # a detection of nothing known becomes a known trolley once seen this often
    confirm_window: 0.25       # [s] each of those sightings within this of the one before
    sighting_memory: 20        # a seen trolley's estimate is an exponential mean over about this many sightings, so that it follows the localisation's corrections (0: the mean of all)
    gone_after: 20             # camera frames a seen trolley in clear view goes undetected before it counts as gone (0: never)
    gone_range: 4.0            # [m] clear view: up to this far from the camera
    gone_returns: 3            # a frame without a detection counts only with fewer LiDAR returns than this in the trolley's footprint and none in front of it (0: the camera alone)
    gone_margin: 0.15          # [m] that footprint grown by this
    proposal_match_distance: 1.0 # [m] a detection this near a proposal confirms it
    approach_ignore_margin: 0.15 # [m] the trolley's footprint grown by this is ignored by the safety check on the final approach
    approach_contact: 0.02     # [m] ... but the final approach stops there (arrived) once the footprint would come this near one of its returns below approach_contact_below: the trolley's frame, where the estimate put it too deep (0: off)
    approach_contact_below: 0.8 # [m] returns below this height are the trolley's frame (its handle bar, higher, passes over the bumper)
    grasp_clear_margin: 0.2    # [m] a grasped trolley's footprint grown by this is cleared in the map
    approach_position_tolerance: 0.06 # [m] the final approach ends this near the grasp pose
    approach_heading_tolerance: 0.06 # [rad]
  workers:                     # the worker model: threads, and the work one control period buys
    threads: 2                 # threads that plan and select for the control loop (0: on the loop's thread; the same mission)
    planning_per_period: 6000.0 # [units] search expansions (and checker builds, grid cells / 200) one control period buys
    selection_per_period: 200000.0 # [units] target selection's work (oracle cells settled, footprint checks) one control period buys
  planning:                    # Hybrid A*, Sec. IV-D
    xy_resolution: 0.2         # [m] search cells
    heading_bins: 72
    step: 0.3                  # [m] arc length of one motion primitive
    steer_samples: 5           # steering angles from -max to +max (odd)
    steer_fraction: 0.85       # of the steering limit the paths use
    allow_reverse: true
    reverse_penalty: 2.0       # cost factor of reversing
    switch_penalty: 2.0        # [m] added at a change of direction
    clearance_margin: 0.1      # [m] kept between the footprint and obstacles
    steer_penalty: 0.1         # [m/rad] per metre driven with the wheel turned
    steer_change_penalty: 0.2  # [m/rad] per change of the steering angle
    unknown_blocks: true       # unknown cells are obstacles
    heuristic_weight: 1.5      # f = g + w·h (weighted A*)
    analytic_every: 4          # try the Reeds–Shepp shot every N expansions
    analytic_heuristic_radius: 8.0 # [m] within this of the goal the heuristic also takes the Reeds–Shepp length
    max_expansions: 200000     # the search budget (no clock)
    escape_margin: 0.02        # [m] a blocked start may be left by states whose body keeps this clear
    escape_radius: 2.0         # [m] ... within this of the start
    smoother:                  # Dolgov et al. 2010, every path found
      iterations: 0            # gradient iterations (0: off)
      smooth_weight: 0.25      # the pull towards straight
      obstacle_weight: 0.5     # the push from obstacles
      push_clearance: 0.15     # [m] beyond the margin, where the push acts
      curvature_slack: 1.05    # the bound: max(the path's, slack x the planning limit)
  nmpc:                        # Sec. IV-D; the limits are robot.base's
    horizon: 20                # N steps
    dt: 0.1                    # [s]
    w_position: 10.0           # per m² of position error
    w_heading: 5.0             # per rad²
    w_speed: 1.0               # per (m/s)²
    w_accel: 0.1
    w_steer: 0.1
    w_accel_rate: 0.5          # per (m/s²)² and step
    w_steer_rate: 1.0          # per rad² and step
    terminal_factor: 5.0
    max_iterations: 50         # Ipopt's (no clock)
    warm_start_duals: true     # start from the last solve's multipliers too (fewer barrier iterations)
    warm_mu_init: 1e-07        # the barrier parameter a warm start of the multipliers begins at
  follower:                    # the NMPC's reference from a path
    max_lateral_accel: 0.5     # [m/s²] curve speed
    stop_decel: 0.8            # [m/s²] the profile's braking
    start_accel: 0.5           # [m/s²] the reference's start from rest
    goal_position_tolerance: 0.2 # [m]
    goal_heading_tolerance: 0.1 # [rad]
    cusp_tolerance: 0.15       # [m] a change of direction is reached within this
    max_cross_track: 0.5       # [m] farther is off the path (re-plan)
    steer_rate_fraction: 0.6   # of the steering rate the speed profile plans with
    min_turn_speed: 0.3        # [m/s]
    clearance_slow_speed: 0.3  # [m/s] near obstacles: the profile's speed at zero body clearance
    clearance_full_speed: 0.5  # [m] the body clearance from which the profile may drive at full speed
    solve_every: 1             # the NMPC is solved every N-th control period, its command held between (fast profile: 2)

sim:
  lidar_rate: 10.0             # [Hz]
  control_rate: 20.0           # [Hz]
  coverage_resolution: 0.1     # [m] ground-truth coverage grid
  coverage_range: 0.0          # [m] floor counts as covered within this of the LiDAR (0 = as far as its rays reach)
  lidar:                       # Ouster OS1-64-like
    rows: 64                   # beams
    cols: 1024                 # columns of one revolution
    vertical_fov_deg: 90.0     # symmetric about the horizon
    max_range: 10.0            # [m] as in the paper's simulations
    min_range: 0.3             # [m] closer returns are dropped
    range_noise: 0.01          # [m] std-dev of Gaussian range noise
    dropout: 0.0               # probability that a return is lost
  camera:                      # the trolley detector's errors
    position_noise: 0.03       # [m] std-dev of the reported position
    heading_noise: 0.03        # [rad] std-dev of the reported heading
    miss_rate: 0.0             # probability that a visible trolley is missed
    dock_marker_height: 2.5    # [m] the dock's marker stands this high over the dock (0 = no marker)
    dock_marker_range: 6.0     # [m] the camera sees the marker this far
  faults:                      # injected faults (docs/RELIABILITY.md), all off by default
    odometry_drift: 0.0        # the odometry's translation is off by this fraction of the distance driven
    yaw_drift: 0.0             # [deg/min] the odometry's heading turns away from the truth this fast while the base moves
    jump_time: -1.0            # [s] the odometry jumps once at this simulated time (a relocalisation); negative = never
    jump_distance: 0.5         # [m] the jump's length, in a random direction
    jump_yaw: 5.0              # [deg] and its turn, of a random sign
    lidar_burst_interval: 0.0  # [s] LiDAR frames are lost in bursts starting on average this often (0 = never, else at least 1 s)
    lidar_burst_min: 0.5       # [s] a burst lasts at least this
    lidar_burst_max: 2.0       # [s] and at most this
    lidar_frozen_rate: 0.0     # probability that a frame repeats the previous one (a frozen driver)
    camera_false_positive: 0.0 # probability per camera frame of a trolley reported where there is none
    grasp_failure: 0.0         # probability that a grasp that would have held fails
    slip_interval: 0.0         # [s] a held trolley slips out after this long on average; 0 = never
    people: 0                  # people walking through the building (they wait for the robot)
    people_speed_min: 1.0      # [m/s] each walks at a speed between this
    people_speed_max: 1.5      # [m/s] and this
    door_close_time: -1.0      # [s] one of the world's doors closes at this simulated time; negative = never
    trolleys_moved: 0          # trolleys moved by someone after the camera first saw them
    move_delay: 30.0           # [s] each moves this long after it was first seen
