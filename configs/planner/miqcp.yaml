# MIQCP jump planner (planners.miqcp.config.PlannerConfig). Each key's meaning, unit and range:
# docs/settings.md; the method: docs/planner.md. Resolutions default to the paper's benchmark
# (Sec. III-B): N_r = 3, N_theta = 5, N_t = 3.
n_r: 3
n_theta: 5
sdp_points: 0
n_t: 3
refine_factor: 4
refine_factor_one_jump: 8
dense_check: 201
flight_time_step: 0.02    # s
flight_time: [0.05, 0.8]  # s
takeoff_vx: [-1.5, 3.5]   # m/s
takeoff_vz: [-1.0, 4.5]   # m/s
max_jumps: 3
jump_limit: 8
max_sequences: 3000
edge_margin: 0.04         # m: the closed loop's landing-error p99 over the seven suites
                          # (benchmarks/results/suite_fidelity.md)
landing_descent: 0.0      # m/s
final_landing_speed: [1.2, 1.0]  # m/s
swing_speed: 2.5          # m/s
step_margin: 0.2          # m
step_up_margin: 0.08      # m
riser_margin: 0.08        # m
step_down_com_margin: 0.15  # m
flight_clearance: [0.15, 0.2]  # m
clearance_fractions: [0.5, 0.75]
base_clearance: 0.02      # m
base_clearance_fractions: [0.1, 0.2, 0.3, 0.4]
tucked_foot_depth: 0.152  # m: configs/env/legjump.yaml's swing_tuck_depth + the foot's radius
tucked_foot_fractions: [0.3, 0.4, 0.5]  # swing_retract .. swing_end - swing_extend
knee_clearance: 0.02      # m
swing_extension: [0.5, 0.85]  # configs/env/legjump.yaml's swing_end - swing_extend, swing_end
min_extend_time: 0.04     # s: configs/env/legjump.yaml's min_extend_time
min_normal_force: 2.0     # N
flight_model_iterations: 8
flight_model_tolerance: 0.005  # m
groups:
  - dynamics
  - flight
  - footholds
  - friction
  - cells
  - torque
  - swing_speed
  - step_margins
  - landing_speeds
  - flight_clearance
  - base_clearance
  - knee_clearance
  - normal_force
solver: HIGHS
torque_model: polygon
polygon_sides: 16
relax_cells_min_jumps: 1
max_rounds: 30
torque_tighten: 0.97
cell_shrink: 0.001        # m
workers: 2
sequence_window: 0.05
repair: true
repair_window: 0.01
repair_lp_tries: 4
repair_lp_cells: 2
repair_retries: 3
mip_gap: 1.0e-4
time_limit_s: 120.0       # s
highs_options:            # the heuristics below cost more than they find on these models
  output_flag: false
  threads: 1
  mip_heuristic_run_rins: false
  mip_heuristic_run_rens: false
  mip_heuristic_run_root_reduced_cost: false
  mip_allow_restart: false
  mip_heuristic_run_feasibility_jump: false
  mip_allow_cut_separation_at_nodes: false
  mip_pscost_minreliable: 1
