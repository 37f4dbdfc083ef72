# A 20 cm gap to cross; the far platform holds the goal.
name: gap
segments:
  - [[-0.5, 0.0], [0.25, 0.0]]
  - [[0.45, 0.0], [1.4, 0.0]]
goal: [0.6, 0.9]
start: 0.0
