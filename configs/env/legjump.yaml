# Settings of LegJumpEnv and its jump controller; dataclass leg_env.env_config.EnvConfig.
# Every key can be overridden by a keyword argument of the env (gym.make("LegJump-v1", ...)).
timestep: 0.001          # s, physics and control tick (1 kHz, the rig's loop rate)
max_jumps: null          # jumps per episode before truncation; null: from the course, at least
min_jumps: 6             #   this many and jumps_per_metre per m from the start to the goal's far
jumps_per_metre: 2.0     #   end (rounded up), so a long course gets the budget it needs (9 m: 17)
settle_time: 0.5         # s the robot must stay up on the goal after the last touchdown
reset_settle_time: 0.2   # s of standing control after reset, before the first jump
max_settle_time: 10.0    # s, bound of the two above: a reset or step simulates them tick by tick
                         #   (1e9 s would run for days); 10 s is 20 times the longest in use
stand_height: 0.25       # m, CoM above the foot when standing (start and settle pose)
difficulty: 0.5          # random terrains: generate_terrain difficulty in [0, 1]
n_obs_segments: 4        # terrain segments in the observation, from the current one on
render_width: 640        # px
render_height: 360       # px
enforce_landing_limits: false  # a landing past the robot YAML's landing_limits fails the jump
                         #   (hard_landing); false: info["landing_violations"] reports it only.
                         #   Why false: docs/agents.md "Landing limits"
domain_randomization: null  # per-episode scales of the simulated robot's mass, link masses,
                         #   friction and torque limits, and observation noise and bias, for
                         #   training; null: nominal (docs/agents.md, "Domain randomization
                         #   and the wide distribution")
controller:
  swing_kp: 400.0        # N/m, flight PD on the foot position relative to the base
  swing_kd: 8.0          # N s/m; with ~0.03 kg effective foot mass, slightly over-damped
  swing_tuck_depth: 0.14 # m, foot below the hip while tucked (the leg folded, r_min 0.12 m)
  swing_lift: 0.04       # m, via point above the straight swing when there is no edge to clear
  swing_retract: 0.3     # the phases of the swing, as shares of the predicted flight time:
  swing_extend: 0.35     #   retract to the tuck by 0.3, extend during the 0.35 before 0.85,
  swing_end: 0.85        #   so the foot is at foot_target before touchdown
  min_extend_time: 0.04  # s, shortest extension (when the leg stays tucked over a step)
  landing_reach: 0.02    # m, how far under a surface the held foot's path may peak and still land
                         #   there, at its apex (a jump planned to land at its apex, flown low)
  corner_skim: 0.01      # m, the held foot's path coming down this close to a corner where the
                         #   ground turns down skims over it and lands beyond (planned footholds
                         #   keep edge_margin from segment ends)
  stand_kp_x: 40.0       # N/m, standing/settle PD of the CoM over the foot, horizontal: soft, so
  stand_kd_x: 12.0       # N s/m  a landing at ~1 m/s is braked, not thrown over the foot
  stand_kp_z: 300.0      # N/m, vertical: stiff enough to catch the landing
  stand_kd_z: 33.0       # N s/m, about critically damped for 0.91 kg
  stand_friction: 0.8    # fraction of the friction coefficient the settle GRF and the stance
                         #   feedback may use
  stance_kp: 300.0       # N/m, stance feedback on the CoM's position error from the trajectory
  stance_kd: 30.0        # N s/m  the action's GRF implies from the touchdown state; 0, 0: the
                         #   paper's feedforward (benchmarks/results/suite_fidelity.md)
  stance_max_correction: 5.0  # N, bound on each axis of the feedback force
  min_flight_time: 0.02  # s of no contact before a new contact counts as touchdown
  max_flight_time: 1.5   # s without touchdown before "no_touchdown"
  slip_limit: 0.03       # m the foot may slide during stance before "slip"
  wall_tolerance: 0.006  # m the foot centre may sit below the surface at touchdown (contact depth)
  overextension: 0.995   # leg length / (thigh + shank) beyond which the leg is "overextended"
  fall_height: 0.08      # m, settle fails if the CoM gets this close to the ground
reward:
  progress: 10.0         # per m the foothold moves towards the goal region
  success: 10.0          # once, when the robot has settled on the goal
  failure: -10.0         # once, on any failure
  torque_saturation: -1.0  # times the fraction of ticks with a clamped torque
