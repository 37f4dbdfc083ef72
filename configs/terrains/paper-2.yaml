# Shaped like the paper's second experiment (Fig. 6, Fig. 8): a sloped stepping stone, then a
# goal platform 0.66 m high that one jump cannot reach. The numbers are the design page's example.
name: paper-2
segments:
  - [[-0.5, 0.0], [0.35, 0.0]]
  - [[0.55, 0.2], [0.75, 0.35]]   # the sloped stone (36.9 deg); the robot cannot rest on it
  - [[1.0, 0.66], [1.6, 0.66]]
goal: [1.1, 1.5]
start: 0.0
