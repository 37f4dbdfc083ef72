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
seed: 0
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
  path: /root/.cache/legjump/expert/62bfd9f0fe51c4a830c6.npz
  cached: false
  planner_time_s: 164.3
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 550
  no_plan_states: 0
  untrained_val_mse: 0.319816
  val_mse: 0.096129
  train_mse: 0.059827
  best_epoch: 63
  heldout_success_rate: 0.825
  expert_success_rate: 1.0
  wall_time_s: 193.5
- round: 1
  beta: 0.5
  episodes: 360
  samples: 670
  no_plan_states: 7
  untrained_val_mse: 0.342255
  val_mse: 0.099719
  train_mse: 0.058053
  best_epoch: 67
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 243.5
- round: 2
  beta: 0.25
  episodes: 420
  samples: 793
  no_plan_states: 8
  untrained_val_mse: 0.325768
  val_mse: 0.091684
  train_mse: 0.063821
  best_epoch: 50
  heldout_success_rate: 0.8
  expert_success_rate: 1.0
  wall_time_s: 296.1
- round: 3
  beta: 0.125
  episodes: 480
  samples: 907
  no_plan_states: 11
  untrained_val_mse: 0.327127
  val_mse: 0.080694
  train_mse: 0.032761
  best_epoch: 197
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 352.2
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 1020
  no_plan_states: 13
  untrained_val_mse: 0.331824
  val_mse: 0.085023
  train_mse: 0.043072
  best_epoch: 118
  heldout_success_rate: 0.975
  expert_success_rate: 1.0
  wall_time_s: 442.6
budget:
  expert_episodes: 540
  labelled_states: 1020
  wall_time_s: 442.6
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
command: .venv/bin/legjump imitate --method dagger --out runs/dagger-v3-s0 --jobs
  1 --seed 0
