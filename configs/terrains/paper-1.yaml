# Shaped like the paper's first experiment (Fig. 5, Fig. 7): a low obstacle on flat ground,
# then the goal beyond it. Two jumps: onto (or over) the obstacle, then into the goal.
name: paper-1
segments:
  - [[-0.5, 0.0], [0.3, 0.0]]
  - [[0.3, 0.12], [0.5, 0.12]]    # the obstacle: 12 cm walls on both sides
  - [[0.5, 0.0], [1.4, 0.0]]
goal: [0.75, 1.0]
start: 0.0
