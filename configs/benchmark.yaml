# `legjump benchmark` (agents.benchmark; dataclass agents.benchmark.BenchmarkConfig). The terrain
# sets are every bundled suite (configs/suites/) and every bundled terrain (configs/terrains/,
# a one-terrain set); this file only groups them for the aggregates. A set listed nowhere is in
# the group "other", so a new suite or terrain is benchmarked as soon as its YAML exists.
groups:
  generated: [easy, gaps, hard, mixed, slopes, steps, stones]   # the generator's suites
  hand-made: [flat, gap, paper-1, paper-2, slope, slope-up, stairs]   # the first terrains
  gallery: [course-4m, course-9m, drop, gap-wide, ledge-high, pit, slope-27-ledge,
    slope-down-30, stairs-narrow, steps-down, stone-down, stones-tilted]  # the hand-made kinds
                                # the generator never draws (configs/suites/gallery.yaml)
  courses: [long, wild, gallery]  # the course suites: 3-10 m courses, every feature at full
                                # difficulty, and the gallery as one suite
cost_group: generated   # the Pareto plot's costs and success: pooled over this group's sets on
                        # the nominal robot (the sets every policy was built for)
bootstrap_reps: 2000    # stratified-bootstrap resamples of each interquartile-mean interval
profile_points: 21      # success thresholds of a performance profile, evenly in [0, 1]
relaxed_speed_share: 0.7071  # planner-relaxed: its final_landing_speed bounds |v_x| and the
                        # downward v_z each by this share of the robot's landing_limits
                        # touchdown_speed: 1/sqrt(2), the box inside that speed's circle
