# Shaped like the paper's first experiment (Fig. 5, Fig. 7): a low, wide obstacle on flat
# ground and the goal beyond it. The paper's leg stepped on the obstacle; this leg (80 N
# force bound) can also clear it in one jump, and the planner picks whichever costs less.
name: paper-1
segments:
  - [[-0.5, 0.0], [0.3, 0.0]]
  - [[0.3, 0.1], [0.65, 0.1]]     # the obstacle: 10 cm walls on both sides
  - [[0.65, 0.0], [1.6, 0.0]]
goal: [1.0, 1.3]
start: 0.0
