# PPO fine-tuning of a distilled planner policy (`legjump train --init DIR`), in the shape of
# ppo.yaml. The network is the init model's (its net_arch is not read); log_std_init sets the
# exploration anew. The jumps are narrow targets: models/dagger's success falls fast with noise
# on its actions (benchmarks/results/action_noise.json), so the std is small, and a smaller
# learning rate keeps the BC weights from washing out.
LegJump-v3:
  n_timesteps: 1000000
  n_envs: auto             # worker processes (SubprocVecEnv): the machine's cores; --n-envs overrides
  normalize: true          # the init's statistics, kept fixed
  policy: MlpPolicy
  n_steps: 256
  batch_size: 128
  n_epochs: 5
  learning_rate: 0.0001
  gamma: 0.95
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -3.5     # std 0.03
