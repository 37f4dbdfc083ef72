# Settings of LegJumpEnv and its jump controller (leg_env.env_config.EnvConfig). Each key's
# meaning, unit and range: docs/settings.md. Every key can be overridden by a keyword argument
# of the env (gym.make("LegJump-v3", ...)).
timestep: 0.001          # s
max_jumps: null
min_jumps: 6
jumps_per_metre: 2.0     # jumps/m (a 9 m course: 17)
settle_time: 0.5         # s
reset_settle_time: 0.2   # s
max_settle_time: 10.0    # s: 20 times the longest in use
stand_height: 0.25       # m
difficulty: 0.5
n_obs_segments: 4
render_width: 640        # px
render_height: 360       # px
enforce_landing_limits: false  # why false: docs/agents.md, "Landing limits"
domain_randomization: null  # training only: docs/agents.md, "Domain randomization and the wide
                         #   distribution"
controller:
  swing_kp: 400.0        # N/m
  swing_kd: 8.0          # N s/m
  swing_tuck_depth: 0.14 # m (the folded leg's r_min: 0.12 m)
  swing_lift: 0.04       # m
  swing_retract: 0.3
  swing_extend: 0.35
  swing_end: 0.85
  touchdown_retraction: true  # sweep the leg back into a glancing touchdown (docs/design.md)
  min_extend_time: 0.04  # s
  landing_reach: 0.02    # m
  corner_skim: 0.01      # m
  stand_kp_x: 40.0       # N/m
  stand_kd_x: 12.0       # N s/m
  stand_kp_z: 300.0      # N/m
  stand_kd_z: 33.0       # N s/m: about critically damped for 0.91 kg
  stand_friction: 0.8
  stance_kp: 300.0       # N/m
  stance_kd: 30.0        # N s/m (0, 0 against the feedforward: benchmarks/results/suite_fidelity.md)
  stance_max_correction: 5.0  # N
  stance_inverse_dynamics: true
  min_flight_time: 0.02  # s
  max_flight_time: 1.5   # s
  slip_limit: 0.03       # m
  wall_tolerance: 0.006  # m
  overextension: 0.995
  fall_height: 0.08      # m
reward:
  progress: 10.0         # per m
  success: 10.0
  failure: -10.0
  torque_saturation: -1.0
