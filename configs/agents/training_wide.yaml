# `legjump train --training configs/agents/training_wide.yaml`: training.yaml on the widest
# distribution the generators offer: every kind of the short generator (stones too) and, for
# half of the terrains, courses of the course generator (configs/generator/course.yaml) with
# every feature and lengths from the wild suite's shortest to the long suite's longest. The
# curriculum's difficulty drives both generators; the held-out split is drawn the same way.
features: [flat, step_up, step_down, gap, slope_up, slope_down, stones]
terrain_repeats: 4
curriculum:
  start: 0.0
  step: 0.1
  max: 1.0
  threshold: 0.6
  window: 200
eval:
  freq: 5000
  episodes: 30
  difficulty: 0.5
checkpoint_freq: 20000
critic_warmup: 0
courses:
  share: 0.5               # of the training (and held-out) terrains
  features: [gap, steep_slope, sloped_stone, narrow_stairs, ledge, drop]
  length: [1.5, 10.0]      # m, drawn uniformly per course
