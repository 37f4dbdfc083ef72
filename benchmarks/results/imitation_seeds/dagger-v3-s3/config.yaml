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
seed: 3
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
  path: /root/.cache/legjump/expert/1c3137038b34ea0b8ac6.npz
  cached: false
  planner_time_s: 205.6
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 538
  no_plan_states: 4
  untrained_val_mse: 0.336888
  val_mse: 0.103253
  train_mse: 0.052154
  best_epoch: 79
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 244.9
- round: 1
  beta: 0.5
  episodes: 360
  samples: 656
  no_plan_states: 7
  untrained_val_mse: 0.335263
  val_mse: 0.081295
  train_mse: 0.039419
  best_epoch: 129
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 295.4
- round: 2
  beta: 0.25
  episodes: 420
  samples: 757
  no_plan_states: 11
  untrained_val_mse: 0.336336
  val_mse: 0.084767
  train_mse: 0.055016
  best_epoch: 70
  heldout_success_rate: 0.975
  expert_success_rate: 1.0
  wall_time_s: 356.8
- round: 3
  beta: 0.125
  episodes: 480
  samples: 875
  no_plan_states: 13
  untrained_val_mse: 0.333706
  val_mse: 0.084186
  train_mse: 0.05085
  best_epoch: 152
  heldout_success_rate: 0.975
  expert_success_rate: 1.0
  wall_time_s: 428.6
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 992
  no_plan_states: 14
  untrained_val_mse: 0.328088
  val_mse: 0.069368
  train_mse: 0.048466
  best_epoch: 94
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 524.6
budget:
  expert_episodes: 540
  labelled_states: 992
  wall_time_s: 524.6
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
command: .venv/bin/legjump imitate --method dagger --out runs/dagger-v3-s3 --jobs
  1 --seed 3
