# A 40 cm drop off a ledge, then flat ground with the goal further on: the landing after the drop must be caught and turned into another jump (the final landing's speed is bounded).
name: drop
segments:
  - [[-0.5, 0.4], [0.4, 0.4]]
  - [[0.4, 0], [2.2, 0]]
goal: [1.4, 1.7]
start: 0.0
