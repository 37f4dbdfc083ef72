# TD3 on LegJump-v3, rl-baselines3-zoo shape (see ppo.yaml); noise_type/noise_std as in the
# zoo: Gaussian action noise of that standard deviation in the [-1, 1] action box.
LegJump-v3:
  n_timesteps: 1000000
  n_envs: auto             # worker processes (SubprocVecEnv): the machine's cores; --n-envs overrides
  normalize: true
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  gamma: 0.95
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
