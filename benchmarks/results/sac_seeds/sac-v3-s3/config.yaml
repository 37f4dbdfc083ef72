algo: sac
env_id: LegJump-v3
seed: 3
normalize: true
hyperparams:
  n_timesteps: 40000
  n_envs: 1
  normalize: true
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  gamma: 0.95
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs:
    net_arch: &id001
    - 256
    - 256
    activation_fn: relu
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
    activation_fn: relu
  use_sde: false
budget:
  timesteps: 40000
  wall_time_s: 1941.9
  jumps_per_s: 20.6
  best_eval_success_rate: 0.8333333333333334
python: 3.11.7
versions:
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.2.0
  numpy: 2.4.6
  legjump: 0.1.0
git_commit: 09c26074437e8b06db6403b4deefc9c76cdef25a
git_dirty: true
command: .venv/bin/legjump train --algo sac --out runs/sac-v3-s3 --timesteps 40000
  --n-envs 1 --seed 3
