# The hand-made terrains of configs/terrains (each file says what it tests): the paper's two
# experiments, steep slopes, sloped stones, narrow stairs, a pit, steps and drops, high ledges,
# wide gaps and two long courses. The env's jump budget follows each course's length.
name: gallery
terrain_files: [flat, gap, paper-1, paper-2, slope, slope-up, stairs, slope-27-ledge, stone-down,
  stairs-narrow, pit, steps-down, ledge-high, drop, slope-down-30, stones-tilted, gap-wide,
  course-4m, course-9m]
