# Gaps to cross (falling in is a failure).
name: gaps
seed: 1002
n_terrains: 50
difficulty: 0.6
features: [gap, flat]
