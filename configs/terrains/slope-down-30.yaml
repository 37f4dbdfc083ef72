# A 30° slope down (μ = 0.8 holds a stance to 38.7°) between two platforms: a stance on a steep down-slope.
name: slope-down-30
segments:
  - [[-0.5, 0.3], [0.3, 0.3]]
  - [[0.3, 0.3], [0.8196, 0]]
  - [[0.8196, 0], [1.9, 0]]
goal: [1.3, 1.6]
start: 0.0
