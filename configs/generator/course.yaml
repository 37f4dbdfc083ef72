# The course generator (leg_env.course_gen.generate_course; dataclass leg_env.course_gen.CourseSpec).
# Every range is [easiest, hardest]: at difficulty d a value is drawn uniformly between the
# easiest and easiest + d * (hardest - easiest). Lengths and heights in m, angles in deg.
start_platform: [0.8, 0.5]   # length of the start platform; the start lies 0.2 m before its end
platform: [0.7, 0.3]         # ground after each feature, before the next
goal_platform: [1.0, 0.8]    # the last platform (the goal lies on it)
goal_width: [0.3, 0.2]       # the goal region, 0.2 m before the course's end
gap:                         # a gap, then a platform up or down
  width: [0.15, 0.35]
  rise: [0.0, 0.2]           # |height change| of the platform after it
  down_share: 0.4            # share of gaps whose platform lies lower
steep_slope:                 # a ramp up or down; friction 0.8 holds a stance to 38.7 deg
  angle_deg: [20.0, 35.0]
  length: [0.3, 0.5]
sloped_stone:                # a gap, a short stone tilted up or down, a gap
  width: [0.3, 0.15]
  angle_deg: [8.0, 20.0]
  gap: [0.1, 0.3]
  rise: [0.0, 0.15]
narrow_stairs:               # steps with vertical risers, up or down
  steps: [2, 4]
  tread: [0.2, 0.15]
  rise: [0.12, 0.26]
ledge:                       # a wall straight up (the gallery's ledge-high plans 0.55 m)
  height: [0.2, 0.5]
drop:                        # a wall straight down
  height: [0.15, 0.4]
