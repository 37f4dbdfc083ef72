# A 27° slope (friction μ = 0.8 allows ≤ 38.7°) that ends at a 10 cm ledge wall: stance on a steep slope, then a step up onto the goal.
name: slope-27-ledge
segments:
  - [[-0.5, 0], [0.3, 0]]
  - [[0.3, 0], [0.7, 0.2038]]
  - [[0.7, 0.3038], [1.5, 0.3038]]
goal: [1, 1.3]
start: 0.0
