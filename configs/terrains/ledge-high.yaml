# A 55 cm wall straight up from flat ground, the goal on top: a high ledge (the planner reaches it with a hop, then one jump up; τ_max = 10 N m).
name: ledge-high
segments:
  - [[-0.5, 0], [0.5, 0]]
  - [[0.5, 0.55], [1.4, 0.55]]
goal: [0.8, 1.1]
start: 0.0
