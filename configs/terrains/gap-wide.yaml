# A 1 m gap between two flat platforms: a flight near the longest the torque limits allow (the plan's worst torque ratio is 0.98).
name: gap-wide
segments:
  - [[-0.5, 0], [0.2, 0]]
  - [[1.2, 0], [2.0, 0]]
goal: [1.4, 1.7]
start: 0.0
