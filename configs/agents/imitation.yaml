# Planner distillation (`legjump imitate`; dataclass agents.imitation_config.ImitationConfig).
# The learner is PPO's MlpPolicy with configs/agents/ppo.yaml's network, so that
# `legjump train --init DIR` fine-tunes it with PPO.
features: [flat, step_up, step_down, gap, slope_up, slope_down]   # terrain kinds of the data
difficulty: [0.1, 0.9]     # each episode's generator difficulty, uniform in this range
episodes: 300              # expert episodes of the BC data set (--episodes overrides)
expert_mode: replan        # planner:replan labels (replans from every touchdown)
heldout:                   # held-out split, success logged per round
  episodes: 40
  difficulty: 0.5          # the mixed suite's
bc:
  epochs: 300              # full passes over the data set
  batch_size: 256
  learning_rate: 0.001     # Adam
  validation_fraction: 0.1 # share of episodes held out for the action error
  log_std_init: -2.0       # the saved policy's std (0.14 in [-1, 1] units); evaluation is
                           # deterministic, and a fine-tuning sets its own (ppo_finetune.yaml)
dagger:
  rounds: 4                # --rounds overrides
  episodes_per_round: 60
  beta0: 0.5               # probability that the expert acts in round 1 ...
  beta_decay: 0.5          # ... times this per later round (0.5, 0.25, 0.125, ...)
