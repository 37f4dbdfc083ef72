# Four steps of 0.15–0.2 m treads rising 0.22–0.26 m each, the goal on the top: a tall step up onto a tread shorter than the foothold margins leave room for, then the settle up there.
name: stairs-narrow
segments:
  - [[-0.5, 0], [0.25, 0]]
  - [[0.25, 0.22], [0.43, 0.22]]
  - [[0.43, 0.48], [0.58, 0.48]]
  - [[0.58, 0.72], [0.78, 0.72]]
  - [[0.78, 0.95], [1.55, 0.95]]
goal: [1.05, 1.4]
start: 0.0
