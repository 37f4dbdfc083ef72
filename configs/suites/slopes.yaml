# Slopes up to 30 degrees.
name: slopes
seed: 1004
n_terrains: 50
difficulty: 1.0
features: [slope_up, slope_down, flat]
