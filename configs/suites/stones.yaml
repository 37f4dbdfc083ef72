# Narrow platforms (0.12-0.3 m) between gaps, at different heights, some sloped.
name: stones
seed: 1007
n_terrains: 50
difficulty: 0.5
features: [stones]
