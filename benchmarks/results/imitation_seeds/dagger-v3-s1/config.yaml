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
seed: 1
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
  path: /root/.cache/legjump/expert/831059e3416ebe4fa9a5.npz
  cached: false
  planner_time_s: 222.2
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 538
  no_plan_states: 0
  untrained_val_mse: 0.330755
  val_mse: 0.099685
  train_mse: 0.053071
  best_epoch: 84
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 269.7
- round: 1
  beta: 0.5
  episodes: 360
  samples: 645
  no_plan_states: 0
  untrained_val_mse: 0.326401
  val_mse: 0.088798
  train_mse: 0.059235
  best_epoch: 68
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 318.8
- round: 2
  beta: 0.25
  episodes: 420
  samples: 757
  no_plan_states: 2
  untrained_val_mse: 0.331428
  val_mse: 0.070657
  train_mse: 0.044584
  best_epoch: 96
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 380.3
- round: 3
  beta: 0.125
  episodes: 480
  samples: 866
  no_plan_states: 4
  untrained_val_mse: 0.334661
  val_mse: 0.083267
  train_mse: 0.05876
  best_epoch: 112
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 465.4
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 987
  no_plan_states: 4
  untrained_val_mse: 0.327164
  val_mse: 0.070658
  train_mse: 0.053894
  best_epoch: 73
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 549.0
budget:
  expert_episodes: 540
  labelled_states: 987
  wall_time_s: 549.0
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
command: .venv/bin/legjump imitate --method dagger --out runs/dagger-v3-s1 --jobs
  1 --seed 1
