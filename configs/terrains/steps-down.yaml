# Three 12 cm steps down onto short treads, the goal at the bottom: the knee trails past each edge and the final landing comes down from height.
name: steps-down
segments:
  - [[-0.5, 0.36], [0.3, 0.36]]
  - [[0.3, 0.24], [0.6, 0.24]]
  - [[0.6, 0.12], [0.9, 0.12]]
  - [[0.9, 0], [1.9, 0]]
goal: [1.3, 1.6]
start: 0.0
