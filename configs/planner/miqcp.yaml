# MIQCP jump planner (planners.miqcp; dataclass planners.miqcp.config.PlannerConfig). The method
# and why each of legjump's additions exists: docs/planner.md. Resolutions default to the
# paper's benchmark (Sec. III-B): N_r = 3, N_theta = 5, N_t = 3.
n_r: 3                    # radial cells of the workspace
n_theta: 5                # angular cells of the workspace
sdp_points: 0             # points per cell the torque ellipse holds at; 0 = the cell's vertices
n_t: 3                    # CoM/GRF samples per stance (paper's N_t), at equal phases incl. ends
refine_factor: 4          # refinement candidate samples per interval between two N_t samples
refine_factor_one_jump: 8 # the same for 1-jump plans (replans after each landing; a small model)
dense_check: 201          # instants per stance where true torques and Ω are checked (and by
                          # check_plan)
flight_time_step: 0.02    # s, spacing of the flight-time grid (the flight is exact on it)
flight_time: [0.05, 0.8]  # s, range of the flight time
takeoff_vx: [-1.5, 3.5]   # m/s, range of the take-off velocity x
takeoff_vz: [-1.0, 4.5]   # m/s, range of the take-off velocity z
max_jumps: 3              # fewest-jumps mode tries 1..max_jumps
jump_limit: 8             # most jumps a plan may be asked for
max_sequences: 3000       # most foothold-segment sequences (segments^(jumps-1)) one search opens
edge_margin: 0.04         # m, footholds keep this far from segment ends (covers the closed loop's
                          # landing-error p99 over the seven suites, benchmarks/results/suite_fidelity.md)
landing_descent: 0.0      # m/s, least downward CoM speed at every touchdown (legjump: a touchdown
                          # while rising comes later and farther, as the swing holds the foot)
final_landing_speed: [1.2, 1.0]  # m/s, most |v_x| and downward v_z at the final touchdown (legjump)
swing_speed: 2.5          # m/s per axis, fastest foot motion relative to the CoM (legjump)
step_margin: 0.2          # m, footholds keep this far past a step down (legjump: the trailing knee)
step_up_margin: 0.08      # m, footholds keep this far past a step up (legjump: the foot's swing)
riser_margin: 0.08        # m, intermediate footholds keep this far before a step up (legjump: the
                          # foot lifts clear of its wall before it swings forward)
step_down_com_margin: 0.15  # m, the landing CoM keeps this far past a step-down edge (legjump: the
                          # knee, ahead of the hip, would land on the edge)
flight_clearance: [0.15, 0.2]  # m, least CoM height above the ground flown over (steps, edges), at
clearance_fractions: [0.5, 0.75]  # these shares of each flight (legjump: the leg below the CoM)
min_normal_force: 2.0     # N, least value of the inner GRF coefficients 1-3 (legjump: no lift-off)
flight_model_iterations: 8 # most plans solved per jump count to make the flights agree with a
                          # backend's flight model (the boom rig's; the sim's flight is ballistic)
flight_model_tolerance: 0.005  # m: a plan's flights agree with the model when their shifts are
                          # this close to the model's at its take-offs
groups:                   # constraint groups of the program (planners/miqcp/groups/)
  - dynamics              # the paper's: stance dynamics (Bezier GRF)
  - flight                # ballistic flight on the flight-time grid
  - footholds             # foothold segments (Xi) and the goal
  - friction              # friction cone of each foothold's slope
  - cells                 # workspace cells of Omega
  - torque                # torque ellipses (polygons) of the cells
  - swing_speed           # legjump's: the foot's swing fits the flight time
  - step_margins          # wider foothold margins near steps, CoM past step-down edges
  - landing_speeds        # touchdowns come down; a slow final landing
  - flight_clearance      # the CoM clears the ground it flies over
  - normal_force          # inner GRF coefficients press at least min_normal_force
solver: HIGHS             # HIGHS (polygon MILP) | SCIP | GUROBI | CPLEX | MOSEK
torque_model: polygon     # polygon (MILP, inscribed n-gon) | quadratic (paper's MIQCP)
polygon_sides: 16         # sides of the n-gon inscribed in each torque ellipse
relax_cells_min_jumps: 1  # plans of at least this many jumps start with the cells relaxed to
                          # their hull (relax-and-check); shorter ones use the exact cells
max_rounds: 30            # relax-and-check / refinement rounds before giving up
torque_tighten: 0.97      # factor on the torque bound of used samples next to an instant whose
                          # true torque is violated
cell_shrink: 0.001        # m, how far inside Ω a candidate's boundary rows keep it, and beyond the
                          # violation depth how far cells shrink where Ω is left between samples
workers: 2                # threads solving foothold-segment sequences in parallel
sequence_window: 0.05     # share above the lowest bound within which open sequences take turns
repair: true              # a round whose checks add rows is first re-solved at its flight times
repair_window: 0.01       # share above the round's optimum within which a repair's plan counts
repair_lp_tries: 4        # LPs (every binary fixed) a repair tries before its MILP
repair_lp_cells: 2        # nearest cells per exact sample the repair LPs choose from
repair_retries: 3         # more repairs at the same flight times when a repair's plan fails
                          # the check
mip_gap: 1.0e-4           # relative MIP gap accepted as optimal
time_limit_s: 120.0       # s, per solver call
highs_options:            # HiGHS options; the heuristics below cost more than they find here
  output_flag: false      # no solver log
  threads: 1              # one thread per solve: the planner runs `workers` solves at once
  mip_heuristic_run_rins: false
  mip_heuristic_run_rens: false
  mip_heuristic_run_root_reduced_cost: false
  mip_allow_restart: false
  mip_heuristic_run_feasibility_jump: false
  mip_allow_cut_separation_at_nodes: false
  mip_pscost_minreliable: 1  # less strong branching
