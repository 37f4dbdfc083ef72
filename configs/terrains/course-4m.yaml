# A 4.4 m course of 6 platforms (gaps 0.15–0.35 m, heights −0.15…+0.2 m): several consecutive jumps; more than one plan horizon.
name: course-4m
segments:
  - [[-0.5, 0], [0.3, 0]]
  - [[0.55, 0.1], [1.05, 0.1]]
  - [[1.25, -0.05], [1.85, -0.05]]
  - [[2.2, 0.15], [2.65, 0.15]]
  - [[2.8, 0.05], [3.35, 0.05]]
  - [[3.65, 0.1], [4.45, 0.1]]
goal: [3.85, 4.15]
start: 0.0
