algo: ppo
env_id: LegJump-v3
seed: 4
normalize: true
hyperparams:
  n_timesteps: 60160
  n_envs: 1
  normalize: true
  policy: MlpPolicy
  n_steps: 256
  batch_size: 128
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.95
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    net_arch: &id001
    - 256
    - 256
    activation_fn: tanh
    log_std_init: -0.5
training:
  features:
  - flat
  - step_up
  - step_down
  - gap
  - slope_up
  - slope_down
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
  courses: null
  domain_randomization: null
init: null
start_timesteps: 0
resumed_from: null
network:
  policy: MlpPolicy
  policy_kwargs:
    net_arch: *id001
    activation_fn: tanh
    log_std_init: -0.5
  use_sde: false
budget:
  timesteps: 60160
  wall_time_s: 831.6
  jumps_per_s: 72.3
  best_eval_success_rate: 0.8
python: 3.11.7
versions:
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.2.0
  numpy: 2.4.6
  legjump: 0.1.0
git_commit: cac88f581fb9b93bfb18e765a68cceaad5e015b9
git_dirty: true
command: .venv/bin/legjump train --algo ppo --out runs/ppo-v3-s4 --timesteps 60000
  --n-envs 1 --seed 4
