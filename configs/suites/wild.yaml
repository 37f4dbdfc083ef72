# Every feature of the course generator at full difficulty on 1.5-3 m courses: steep slopes to
# 35 deg, stones tilted to 20 deg, stairs of 0.15 m treads rising to 0.26 m, 0.5 m ledges, 0.4 m
# drops, gaps to 0.35 m. Draws without a plan are dropped (agents/suite_check).
name: wild
seed: 1009
n_terrains: 60
difficulty: 1.0
features: [gap, steep_slope, sloped_stone, narrow_stairs, ledge, drop]
length: [1.5, 3.0]
