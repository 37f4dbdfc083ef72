# A 20 deg ramp up to a plateau with the goal.
name: slope
segments:
  - [[-0.5, 0.0], [0.2, 0.0]]
  - [[0.2, 0.0], [0.6, 0.1456]]
  - [[0.6, 0.1456], [1.4, 0.1456]]
goal: [0.8, 1.1]
start: 0.0
