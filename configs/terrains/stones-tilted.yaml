# Three 20 cm stones after 15–20 cm gaps, tilted +12°, −12° and +8° at different heights: consecutive landings on narrow sloped footholds.
name: stones-tilted
segments:
  - [[-0.5, 0], [0.2, 0]]
  - [[0.37, 0.05], [0.57, 0.09251]]
  - [[0.77, 0.12], [0.97, 0.07749]]
  - [[1.15, 0], [1.35, 0.02811]]
  - [[1.55, 0.05], [2.3, 0.05]]
goal: [1.8, 2.1]
start: 0.0
