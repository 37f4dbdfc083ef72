# A 26.6° slope up to a platform holding the goal: a regression case of the foothold search
# (the program of the samples is checked against the oracle on it).
name: slope-up
segments:
  - [[-0.3, 0.0], [0.3, 0.0]]
  - [[0.3, 0.0], [0.9, 0.3]]
  - [[0.9, 0.3], [1.5, 0.3]]
goal: [1.1, 1.4]
start: 0.0
