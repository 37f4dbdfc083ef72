# PlannerPolicy (planners.policy): margins that keep a plan away from the edges where a small
# tracking error turns success into failure. Dataclass planners.policy.PolicyConfig.
goal_margin: 0.05          # m, the planner aims this far inside the goal interval
foot_target_margin: 0.02   # m, the planned foot target stays this far inside the action box,
                           # leaving room for the leg-mass compensation of the target
friction_safety: 0.85      # the planner's friction coefficient is this times the robot's: a plan
                           # at the cone's edge slips in simulation and loses ~5 % of its impulse
compensation_iterations: 3 # fixed-point steps of the leg-mass foot-target compensation
