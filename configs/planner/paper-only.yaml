# Overrides of miqcp.yaml that switch off what legjump adds to the paper's program (flight
# clearance, swing speed, least normal force, landing speeds, step margins), for comparisons
# with the paper's formulation: load_planner_config(overrides=...).
flight_clearance: []
clearance_fractions: []
swing_speed: 1000.0              # m/s: no bound in practice
min_normal_force: 0.0
landing_descent: -1000.0         # m/s: no bound in practice
final_landing_speed: [1000.0, 1000.0]
step_margin: 0.03                # m, = edge_margin
step_up_margin: 0.03
riser_margin: 0.03
step_down_com_margin: -1000.0    # m: no bound in practice
