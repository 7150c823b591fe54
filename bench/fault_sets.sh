# The fault sets of the reliability benches (issue #34), sourced by
# bench/fault_missions and bench/kill_resume.
#
#   faults_for SEED WORLD SET  ->  the `trolleybot run --set` options
#
# WORLD: office or terminal (the rates: 2 people and one door
# closing in the office, 5 people and no door in the terminal). SET: "all"
# (the rates, drift included), "nodrift" (all but the odometry's
# drift), "world" (people, the door and moved trolleys only) or "drift"
# (the odometry's drift only: 1 % and 0.5°/min). The door closes at a time
# drawn per seed in [60, 240] s; MOVE_DELAY (default 2) is how long after
# its first sighting a trolley is moved.
faults_for() {
  local seed=$1 world_name=$2 set_name=$3 door=$(( 60 + ($1 * 37) % 181 ))
  # A trolley is moved MOVE_DELAY after the simulator's camera first had
  # it in view, once the robot is 3 m or more away. The robot goes for a
  # trolley as soon as it sees it: in the terminal it had every one in its
  # gripper within 20 s (stop 48), so a move after 20 s never came; in the
  # office it was within 3 m of it from 5 s after the sighting until it
  # held it (office seeds 1-4 with 20 s, 1-2 with 5 s: no move). 5 s in
  # the terminal moved 8 trolleys in 9 missions in stop 49 and none in
  # stop 51's seeds 1-3; with 2 s seed 1's first went at 147 s. The
  # summary records the delay since stop 52 (faults.settings). At 0 s the trolley went before the mission had confirmed it
  # (office seed 1: moved at the first frame, never seen).
  local delay="${MOVE_DELAY:-2}"
  local world=(--set sim.faults.people=2 --set sim.faults.door_close_time=$door --set sim.faults.trolleys_moved=2
               --set sim.faults.move_delay=$delay)
  [[ "$world_name" == terminal ]] && world=(--set sim.faults.people=5 --set sim.faults.trolleys_moved=2
                                             --set sim.faults.move_delay=$delay)
  local sensors=(--set sim.faults.lidar_burst_interval=60 --set sim.faults.camera_false_positive=0.02
                 --set sim.faults.grasp_failure=0.2 --set sim.faults.lidar_frozen_rate=0.01)
  local drift=(--set sim.faults.odometry_drift=0.01 --set sim.faults.yaw_drift=0.5)
  case "$set_name" in
    all) echo "${world[@]} ${sensors[@]} ${drift[@]}" ;;
    nodrift) echo "${world[@]} ${sensors[@]}" ;;
    world) echo "${world[@]}" ;;
    drift) echo "${drift[@]}" ;;
    *) echo "FAULTS must be all, nodrift, world or drift, got '$set_name'" >&2; return 2 ;;
  esac
}
