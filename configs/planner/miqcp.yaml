# MIQCP jump planner (planners.miqcp, dataclass planners.miqcp.config.PlannerConfig).
# Resolutions default to the paper's benchmark (Sec. III-B): N_r = 3, N_theta = 5, N_t = 3.
n_r: 3                    # radial cells of the workspace
n_theta: 5                # angular cells of the workspace
sdp_points: 0             # sample points per cell for X_d; 0 = the cell's vertices (paper)
n_t: 3                    # CoM/GRF samples per stance (paper's N_t), at equal phases incl. ends
refine_factor: 4          # candidate samples per interval between two N_t samples (refinement;
                          # 8: paper-2 0.62 vs 0.56-0.60 s, τ=6 N m 0.24 vs 0.26 s, one run)
refine_factor_one_jump: 8 # the same for 1-jump plans (replans after each landing), whose model is
                          # small: 21 perturbed last-jump replans on paper-2's stone, median
                          # 0.042 s (8) vs 0.058 s (4) vs 0.045 s (16)
dense_check: 201          # instants per stance where true torques and workspace are checked
                          # (as many as check_plan uses, so a refined plan always passes it)
flight_time_step: 0.02    # s, flight-time grid (exact flight: McCormick of v*T at grid points;
                          # replaces the paper's 8 x 8 envelope grid, which needed a polish)
flight_time: [0.05, 0.8]  # s, range of T_flt
takeoff_vx: [-1.5, 3.5]   # m/s, range of the take-off velocity x
takeoff_vz: [-1.0, 4.5]   # m/s, range of the take-off velocity z
max_jumps: 3              # fewest-jumps mode tries 1..max_jumps
jump_limit: 8             # most jumps a plan may be asked for
max_sequences: 3000       # most foothold-segment sequences (segments^(jumps-1)) one search opens
edge_margin: 0.03         # m, footholds keep this far from segment ends
landing_descent: 0.0      # m/s, every touchdown comes down at least this fast (ours: the swing
                          # holds the foot relative to the base, so a touchdown while rising
                          # comes later and farther: steps-015 landed 9 cm long). Planner policy,
                          # off vs 0 vs 0.2: steps 0.98 / 1.00 / 0.96, mixed 1.00 / 1.00 / 0.98,
                          # easy 0.98 / 1.00, gaps and slopes 1.00 both (0.1: steps 0.96, the
                          # other four 1.00); on the intermediate
                          # touchdowns only, easy 0.98 (easy-009's final touchdown). It slows
                          # paper-1 (0.24 -> 0.40 s, the search path), speeds up paper-2
                          # (0.58 -> 0.46 s): same-run A/B, 4 x 3 runs
final_landing_speed: [1.2, 1.0]  # m/s, |v_x| and downward v_z of the final touchdown (ours:
                          # a 2 m/s drop onto the goal cannot be caught within 10 N m)
swing_speed: 2.5          # m/s per axis the flight leg moves the foot relative to the CoM (ours:
                          # the paper's massless leg would teleport the foot in a 50 ms hop)
step_margin: 0.2          # m, ... and this far past a step down (ours: the trailing knee clears it)
step_up_margin: 0.08      # m, ... and this far past a step up (ours: the swinging foot clears its corner)
riser_margin: 0.08        # m, intermediate footholds keep this far before a step up (ours: the foot
                          # lifts clear of its wall before it swings forward). Planner policy on
                          # steps: 0.03 (= edge_margin) or 0.05: 0.92; 0.08 or 0.12: 0.98. On
                          # paper-1 (a 10 cm obstacle) it moves the search path: τ=6 N m 9
                          # rounds vs 6, 0.52 vs 0.32 s (same-run A/B, 4 x 3 runs)
step_down_com_margin: 0.15  # m, the CoM lands at least this far past a step-down edge (ours:
                          # landing short of it puts the knee, ahead of the hip, on the edge. Planner
                          # policy success, off vs 0.15: mixed 0.97 vs 1.0, steps 0.82 vs 0.90,
                          # easy 0.92 vs 0.98, gaps and slopes unchanged; 0.05 / 0.1 / 0.2 left
                          # knee contacts or other failures on mixed and steps)
flight_clearance: [0.15, 0.2]  # m the CoM keeps above the ground it flies over (steps, edges) at
clearance_fractions: [0.5, 0.75]  # these shares of each flight; not in the paper (it models
                          # the CoM only), but without it plans skim edges the leg then hits
min_normal_force: 2.0     # N, inner GRF coefficients 1-3 press at least this hard (ours): a GRF
                          # that dips to 0 mid-stance lets the foot lift and slide (seen on paper-2)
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
solver: HIGHS             # HIGHS (polygon MILP) | SCIP | GUROBI | CPLEX | MOSEK. Default HIGHS +
                          # polygon: paper-2 0.24 s vs SCIP polygon 53 s, SCIP quadratic 33 s;
                          # paper-1 0.20 / 11.9 / 17.2 s (one run of benchmarks/planner_speed.py, 2
                          # cores). paper-1: the same optima; paper-2, all on flat ground: 7.192
                          # N s (HiGHS, SCIP polygon), 7.189 N s (SCIP quadratic)
torque_model: polygon     # polygon (MILP, inscribed n-gon) | quadratic (paper's MIQCP)
polygon_sides: 16         # sides of the n-gon inscribed in each torque ellipse
relax_cells_min_jumps: 1  # relax-and-check of the cell disjunction (issue 3, lesson a) for plans
                          # of at least this many jumps; shorter ones use the exact cells from the
                          # start. 1 vs 2, the planner policy on the 5 suites (260 episodes, the
                          # same successes): 1-jump replans median 0.029-0.038 vs 0.065-0.082 s,
                          # p90 0.045-0.059 vs 0.16-0.20 s (perturbed replans on paper-2's stone,
                          # default rows: 0.06-0.08 vs 0.06 s)
max_rounds: 30            # relax-and-check / refinement rounds before giving up
torque_tighten: 0.97      # factor on the torque bound of used samples next to an instant whose
                          # true torque is violated
cell_shrink: 0.001        # m inside Ω a refinement candidate's rows of Ω's boundary keep it, and
                          # beyond the violation depth, where Ω is left between two used samples,
                          # their cells shrink or boundary rows move in
workers: 2                # threads solving foothold-segment sequences in parallel; a free one
                          # closes never-solved sequences beside a batch and takes the upper
                          # half of a proof round (paper-2 0.27 -> 0.25 s, A/B 4 x 3 runs)
sequence_window: 0.05     # foothold-segment sequences within this share of the lowest bound take
                          # turns (one run: best bound first, 0: paper-2 0.54 vs 0.56 s, τ=6 N m
                          # 0.36 vs 0.26 s; all take turns, 1: 0.60 s and 0.28 s)
repair: true              # a round whose checks add rows is first re-solved at its flight times
                          # (only the cell binaries free): paper-2 0.44-0.47 vs 1.6-1.9 s, τ=6 N m
                          # 0.26 vs 1.45-1.49 s (two runs of each)
repair_window: 0.01       # ... looking for a plan within this share above the round's optimum
                          # (within the MIP gap it is the next round's optimum; above it, a plan
                          # that can be the incumbent)
repair_lp_tries: 4        # ... first as LPs with every binary fixed: the flight times, and at each
repair_lp_cells: 2        # exact sample one of its 2 nearest cells (4 LPs at most, nearest
                          # first); the MILP of the cell binaries only when no LP is within the
                          # MIP gap or, as a plan, within the window (16 such MILPs on paper-1/2,
                          # τ=6 N m, replans and 50 suite terrains all ended at the LP's value;
                          # paper-2 0.30 -> 0.27 s with the proof round at once after it).
                          # Against MILP repairs only (A/B, 4 x 3 runs): paper-2 0.39
                          # -> 0.35 s (and a 7.192 N s plan, not 7.300), paper-1 0.31 -> 0.28 s,
                          # τ=6 N m 0.41 / 0.45 s (least 0.39 both); moving-start replans and the
                          # 50 suite terrains: the same plans and times. 1 cell x 1 try:
                          # paper-2 0.40 vs 0.34 s (the 7.300 N s path); 3 x 8: 0.31 vs 0.34 s,
                          # paper-1 and τ=6 the same as 2 x 4 (A/B, 3 x 3 runs)
repair_retries: 3         # a repair whose plan fails the check (rows added) is tried again at
                          # the same flight times, this many times, before the full round: 20
                          # moving-start replans on paper-2, median 0.27 -> 0.20 s, slowest
                          # 0.61 -> 0.34 s (two runs each); paper-1/2, τ=6 N m, 3 jumps and 50
                          # suite terrains: the same plans and times
mip_gap: 1.0e-4           # relative MIP gap accepted as optimal
time_limit_s: 120.0       # per solver call
highs_options:            # HiGHS: sub-MIP heuristics and restarts took half the root time; the
                          # next four back on: paper-2 3.9 vs 0.8 s, paper-1 1.0 vs 0.3 s (one run)
  output_flag: false      # no solver log
  threads: 1              # one thread per solve: the planner runs `workers` solves at once
  mip_heuristic_run_rins: false
  mip_heuristic_run_rens: false
  mip_heuristic_run_root_reduced_cost: false
  mip_allow_restart: false
  mip_heuristic_run_feasibility_jump: false  # these two off: same plans on the 50 suite terrains
  mip_allow_cut_separation_at_nodes: false   # and paper-1/2; paper-2 0.41 -> 0.37 s; fresh
                             # plans on 50 suite terrains 0.194 -> 0.183 s mean (A/B, 4 x 3 runs)
  mip_pscost_minreliable: 1  # less strong branching: paper-2 1.56 -> 1.07 s on the model with
                             # cells at the candidates; on today's, 8 is the same (0.52-0.54 s)
