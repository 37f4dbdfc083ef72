# Everything the generator makes, stones included, at full difficulty: long sequences, high steps.
name: hard
seed: 1006
n_terrains: 60
difficulty: 1.0
features: [flat, step_up, step_down, gap, slope_up, slope_down, stones]
