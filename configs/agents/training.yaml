# Settings of `legjump train` around the algorithm (dataclass agents.curriculum.TrainingConfig).
features: [flat, step_up, step_down, gap, slope_up, slope_down]   # training terrain kinds
terrain_repeats: 4          # episodes per generated terrain (a new one costs a model compile)
curriculum:                # generator difficulty of the training terrains
  start: 0.0               # difficulty of the first terrains
  step: 0.1                # raised by this ...
  max: 1.0
  threshold: 0.6           # ... when the success rate of the last `window` episodes reaches it
  window: 200              # episodes
eval:                      # held-out split for best_model.zip (EvalCallback, by success rate)
  freq: 5000               # jumps between evaluations (summed over the worker envs)
  episodes: 30             # held-out terrains, the same ones at every evaluation
  difficulty: 0.5          # the mixed suite's
checkpoint_freq: 20000     # jumps between checkpoints (summed over the worker envs)
critic_warmup: 0            # jumps with the PPO actor frozen while the value function learns (fine-tuning)
