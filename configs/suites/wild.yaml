# Every feature of the course generator at full difficulty on 1.5-3 m courses: steep slopes to
# 35 deg, stones tilted to 20 deg, stairs of 0.15 m treads rising to 0.26 m, 0.5 m ledges, 0.4 m
# drops, gaps to 0.35 m. Draws without a plan are dropped (agents/suite_check).
name: wild
seed: 1009
n_terrains: 60
difficulty: 1.0
features: [gap, steep_slope, sloped_stone, narrow_stairs, ledge, drop]
length: [1.5, 3.0]
dropped:
  '7': the goal not reached within 7 jumps
  '9': no plan from x = 0.469 m after 4 jump(s)
  '10': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds and flight_clearance and knee_clearance rows (feasible without)'
  '11': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds rows (feasible without)'
  '14': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds and base_clearance rows (feasible without)'
  '23': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds and flight_clearance rows (feasible without)'
  '25': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach with legjump''s landing_speeds rows (feasible without); 3 jump(s) infeasible: torque limits or the workspace Ω'
  '38': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds and flight_clearance and knee_clearance rows (feasible without)'
  '53': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach (kinematics, friction)'
  '55': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds and flight_clearance rows (feasible without)'
  '60': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach (kinematics, friction); 3 jump(s) infeasible: goal out of reach with legjump''s landing_speeds rows (feasible without)'
  '69': 'no plan with 1 to 3 jumps: 1 jump(s) infeasible: goal out of reach (kinematics, friction); 2 jump(s) infeasible: goal out of reach with legjump''s landing_speeds rows (feasible without); 3 jump(s) infeasible: torque limits or the workspace Ω'
