# SAC on LegJump-v3, rl-baselines3-zoo shape (see ppo.yaml).
LegJump-v3:
  n_timesteps: 1000000
  n_envs: auto             # worker processes (SubprocVecEnv): the machine's cores; --n-envs overrides
  normalize: true
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 200000
  learning_starts: 1000    # jumps of uniform random actions before the first update
  batch_size: 256
  gamma: 0.95
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
