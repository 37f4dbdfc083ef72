# Bounds of one jump action (docs/design.md "One env step is one jump"); dataclass
# leg_env.action.ActionBounds. The env's action_space and the planner's variable boxes both
# read this file, so every plan is a valid action.
f_max: 80.0                     # N, |grf_x| <= f_max, 0 <= grf_z <= f_max (about 9 m g)
foot_target_x: [-0.25, 0.25]    # m, foot x relative to the base during flight
foot_target_z: [-0.36, -0.12]   # m, foot z relative to the base (workspace radii 0.12-0.36)
