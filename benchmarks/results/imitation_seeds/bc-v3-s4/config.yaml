algo: ppo
env_id: LegJump-v3
normalize: true
network:
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
    - 256
    - 256
    activation_fn: tanh
    log_std_init: -2.0
  use_sde: false
method: bc
seed: 4
imitation:
  features:
  - flat
  - step_up
  - step_down
  - gap
  - slope_up
  - slope_down
  difficulty:
  - 0.1
  - 0.9
  episodes: 300
  expert_mode: replan
  heldout:
    episodes: 40
    difficulty: 0.5
  bc:
    epochs: 300
    batch_size: 256
    learning_rate: 0.001
    validation_fraction: 0.1
    log_std_init: -2.0
  dagger:
    rounds: 4
    episodes_per_round: 60
    beta0: 0.5
    beta_decay: 0.5
expert_dataset:
  path: /root/.cache/legjump/expert/4f7724e75862f52fd7e3.npz
  cached: true
  planner_time_s: 207.2
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 538
  no_plan_states: 0
  untrained_val_mse: 0.321051
  val_mse: 0.081147
  train_mse: 0.038117
  best_epoch: 117
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 7.8
budget:
  expert_episodes: 300
  labelled_states: 538
  wall_time_s: 7.8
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
command: .venv/bin/legjump imitate --method bc --out runs/bc-v3-s4 --jobs 1 --seed
  4
