# The fast profile: about 3 times the default's simulated seconds per
# second (docs/PERFORMANCE.md, stop 21), for long runs and sweeps
# over many seeds. Overrides only these
# keys (every other one keeps its built-in value):
#   build/apps/trolleybot run --config config/fast.yaml ...
# Measured in docs/PERFORMANCE.md ("The fast profile").
world_model:
  mapper:
    latency_periods: 2     # a scan is mapped two control periods (0.2 s, when the next one arrives) after it
    prepare_thread: true   # arrives, its segmentation done on a second core meanwhile (the same map either way)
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
