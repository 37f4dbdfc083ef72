# Steps up and down with vertical walls.
name: steps
seed: 1003
n_terrains: 50
difficulty: 0.6
features: [step_up, step_down]
