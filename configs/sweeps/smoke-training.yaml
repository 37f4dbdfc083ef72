# Curriculum/eval settings of a smoke sweep (`--budget smoke` of td3-seeds.yaml): the training
# terrains of training.yaml, a 3-terrain held-out split every 150 jumps, no checkpoint.
features: [flat, step_up, step_down, gap, slope_up, slope_down]
terrain_repeats: 4
curriculum:
  start: 0.0
  step: 0.1
  max: 1.0
  threshold: 0.6
  window: 200
eval:
  freq: 150                 # jumps between evaluations
  episodes: 3               # held-out terrains
  difficulty: 0.5
checkpoint_freq: 1000000    # jumps: none within the smoke budget
critic_warmup: 0
