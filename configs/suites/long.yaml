# Courses of 3-10 m from the course generator (configs/generator/course.yaml): gaps between
# platforms at different heights, sloped stones, ledges and drops at medium difficulty; the env's
# jump budget follows each course's length. Draws without a plan are dropped, and listed under
# `dropped` with why (agents/suite_check).
name: long
seed: 1008
n_terrains: 60
difficulty: 0.5
features: [gap, gap, sloped_stone, ledge, drop]
length: [3.0, 10.0]
