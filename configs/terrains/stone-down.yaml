# A 20 cm gap, then a 30 cm stone sloped 15° down, then flat ground: the landing on a down-slope (the foot slides downhill if the touchdown pushes along it).
name: stone-down
segments:
  - [[-0.5, 0], [0.25, 0]]
  - [[0.45, 0.05], [0.75, -0.03038]]
  - [[0.95, -0.05], [1.8, -0.05]]
goal: [1.2, 1.5]
start: 0.0
