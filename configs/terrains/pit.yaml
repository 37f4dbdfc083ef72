# A 40 cm wide pit 25 cm deep between two platforms: jump across it, or down into it and out over its far wall.
name: pit
segments:
  - [[-0.5, 0], [0.3, 0]]
  - [[0.3, -0.25], [0.7, -0.25]]
  - [[0.7, 0], [1.6, 0]]
goal: [1.05, 1.35]
start: 0.0
