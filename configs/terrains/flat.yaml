# Flat ground, goal one or two jumps ahead.
name: flat
segments:
  - [[-0.5, 0.0], [2.0, 0.0]]
goal: [0.5, 0.8]
start: 0.0
