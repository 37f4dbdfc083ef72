# Three 10 cm steps up, goal on the top tread.
name: stairs
segments:
  - [[-0.5, 0.0], [0.2, 0.0]]
  - [[0.2, 0.1], [0.45, 0.1]]
  - [[0.45, 0.2], [0.7, 0.2]]
  - [[0.7, 0.3], [1.4, 0.3]]
goal: [0.85, 1.1]
start: 0.0
