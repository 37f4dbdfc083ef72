# `legjump train --init DIR` settings (see training.yaml): the distilled policy already
# handles the whole range, so the curriculum starts at the mixed suite's difficulty.
features: [flat, step_up, step_down, gap, slope_up, slope_down]
terrain_repeats: 4
curriculum:
  start: 0.5
  step: 0.1
  max: 1.0
  threshold: 0.85
  window: 200
eval:
  freq: 4000
  episodes: 30
  difficulty: 0.5
checkpoint_freq: 20000
critic_warmup: 2048         # jumps (8 rollouts) of the cloned actor, frozen, while the random value
                            # network learns its returns (agents/critic_warmup.py)
