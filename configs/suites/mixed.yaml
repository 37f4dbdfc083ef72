# Everything the generator makes, at medium difficulty: the yardstick for planner vs agents.
name: mixed
seed: 1005
n_terrains: 60
difficulty: 0.5
features: [flat, step_up, step_down, gap, slope_up, slope_down]
