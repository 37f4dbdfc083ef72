# PPO on LegJump-v3 (one jump per step), in the shape of rl-baselines3-zoo's hyperparams files:
# constructor keyword arguments of stable_baselines3.PPO verbatim, plus n_timesteps, n_envs,
# normalize (VecNormalize on observations) and policy_kwargs as data (activation_fn by name).
# Loaded by agents.agent_config.load_algo_config; an unknown key is an error.
LegJump-v3:
  n_timesteps: 1000000     # jumps
  n_envs: auto             # worker processes (SubprocVecEnv): the machine's cores; --n-envs overrides
  normalize: true
  policy: MlpPolicy
  n_steps: 256             # jumps per env per rollout (episodes are 1-6 jumps)
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.95              # episodes are short: a success is at most 6 jumps away
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: tanh
    log_std_init: -0.5     # std 0.6 in [-1, 1] units: wide, so that some untrained jumps land;
                           # with TD3's 0.1 all fail alike (reward -10 each), which leaves PPO
                           # no advantage to follow
