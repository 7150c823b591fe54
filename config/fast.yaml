# The fast profile: about 3.5 times the default's simulated seconds per
# second (office seed 1, idle: 9.4x against 2.5x), for long runs and sweeps
# over many seeds. Overrides only these
# keys (every other one keeps its built-in value):
#   build/apps/trolleybot run --config config/fast.yaml ...
# Measured in docs/PERFORMANCE.md ("The fast profile").
world_model:
  mapper:
    latency_periods: 1     # a scan is mapped one control period (0.1 s) after it arrives ...
    prepare_thread: true   # ... its segmentation done on a second core meanwhile (the same map either way;
                           # at latency 1 it gains little wall time, at 2 it saves 28 %: 10.7x, acceptance not run)
sim:
  lidar_rate: 5.0          # [Hz] every second scan of the default's 10 Hz
  control_rate: 10.0       # [Hz]
  lidar:
    cols: 512              # the OS1's 512-column mode
skills:
  nmpc:
    horizon: 10            # N: the same 2 s horizon ...
    dt: 0.2                # [s] ... in 0.2 s steps
  follower:
    solve_every: 2         # one NMPC solve per step of its own model (0.2 s), its command held between
