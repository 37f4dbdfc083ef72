# Mostly flat ground, goals one or two jumps away. Terrain i is generate_terrain(
# default_rng([seed, i]), difficulty, features): fixed forever for a given file.
name: easy
seed: 1001
n_terrains: 50
difficulty: 0.2
features: [flat, step_up, step_down]
