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
method: dagger
seed: 2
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
  path: /root/.cache/legjump/expert/f6eb327048e62db9e961.npz
  cached: false
  planner_time_s: 254.2
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 538
  no_plan_states: 0
  untrained_val_mse: 0.325117
  val_mse: 0.093918
  train_mse: 0.049187
  best_epoch: 79
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 311.7
- round: 1
  beta: 0.5
  episodes: 360
  samples: 649
  no_plan_states: 7
  untrained_val_mse: 0.331061
  val_mse: 0.068381
  train_mse: 0.042255
  best_epoch: 122
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 357.8
- round: 2
  beta: 0.25
  episodes: 420
  samples: 764
  no_plan_states: 12
  untrained_val_mse: 0.325246
  val_mse: 0.070537
  train_mse: 0.038553
  best_epoch: 118
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 413.2
- round: 3
  beta: 0.125
  episodes: 480
  samples: 878
  no_plan_states: 13
  untrained_val_mse: 0.325751
  val_mse: 0.077226
  train_mse: 0.041602
  best_epoch: 199
  heldout_success_rate: 0.85
  expert_success_rate: 1.0
  wall_time_s: 456.8
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 992
  no_plan_states: 18
  untrained_val_mse: 0.31775
  val_mse: 0.092823
  train_mse: 0.052045
  best_epoch: 72
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 499.2
budget:
  expert_episodes: 540
  labelled_states: 992
  wall_time_s: 499.2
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
command: .venv/bin/legjump imitate --method dagger --out runs/dagger-v3-s2 --jobs
  1 --seed 2
