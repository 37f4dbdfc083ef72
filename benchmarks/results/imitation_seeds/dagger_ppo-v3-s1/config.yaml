algo: ppo
env_id: LegJump-v3
seed: 1
normalize: true
hyperparams:
  n_timesteps: 30208
  n_envs: 1
  normalize: true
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
    log_std_init: -3.5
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
  critic_warmup: 2048
  courses: null
  domain_randomization: null
init: runs/dagger-v3-s1
start_timesteps: 0
resumed_from: null
network:
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
    - 256
    - 256
    activation_fn: tanh
    log_std_init: -2.0
  use_sde: false
budget:
  timesteps: 30208
  wall_time_s: 646.0
  jumps_per_s: 46.8
  best_eval_success_rate: 1.0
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
command: .venv/bin/legjump train --algo ppo --init runs/dagger-v3-s1 --config configs/agents/ppo_finetune.yaml
  --training configs/agents/training_finetune.yaml --out runs/dagger_ppo-v3-s1 --timesteps
  30000 --n-envs 1 --seed 1
