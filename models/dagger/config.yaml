algo: ppo
env_id: LegJump-v0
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
  episodes: 1500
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
    rounds: 6
    episodes_per_round: 60
    beta0: 0.5
    beta_decay: 0.5
expert_dataset:
  path: /root/.cache/legjump/expert/c6ecd9eb10fafd8097f7.npz
  cached: false
  planner_time_s: 2338.6
rounds:
- round: 0
  beta: 1.0
  episodes: 1500
  samples: 2605
  no_plan_states: 18
  untrained_val_mse: 0.333399
  val_mse: 0.061635
  train_mse: 0.039958
  best_epoch: 114
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 1296.0
- round: 1
  beta: 0.5
  episodes: 1560
  samples: 2715
  no_plan_states: 20
  untrained_val_mse: 0.33096
  val_mse: 0.057938
  train_mse: 0.038463
  best_epoch: 116
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 1381.0
- round: 2
  beta: 0.25
  episodes: 1620
  samples: 2819
  no_plan_states: 22
  untrained_val_mse: 0.331354
  val_mse: 0.063334
  train_mse: 0.0549
  best_epoch: 42
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 1470.7
- round: 3
  beta: 0.125
  episodes: 1680
  samples: 2929
  no_plan_states: 25
  untrained_val_mse: 0.33194
  val_mse: 0.065021
  train_mse: 0.049285
  best_epoch: 61
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 1551.4
- round: 4
  beta: 0.0625
  episodes: 1740
  samples: 3036
  no_plan_states: 27
  untrained_val_mse: 0.329449
  val_mse: 0.062184
  train_mse: 0.049921
  best_epoch: 57
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 1633.1
- round: 5
  beta: 0.03125
  episodes: 1800
  samples: 3145
  no_plan_states: 29
  untrained_val_mse: 0.33269
  val_mse: 0.064621
  train_mse: 0.042668
  best_epoch: 121
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 1710.8
- round: 6
  beta: 0.015625
  episodes: 1860
  samples: 3250
  no_plan_states: 33
  untrained_val_mse: 0.326917
  val_mse: 0.062772
  train_mse: 0.047467
  best_epoch: 71
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 1790.7
budget:
  expert_episodes: 1860
  labelled_states: 3250
  wall_time_s: 1790.7
python: 3.11.7
versions:
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.2.0
  numpy: 2.4.6
  legjump: 0.1.0
git_commit: f2cf53409215d06518a9205e26b98e481a97ac82
git_dirty: false
command: /work/wt-agents-run/agents/cli.py imitate --method dagger --episodes 1500
  --rounds 6 --out /work/scratch-agents/dagger_b --jobs 2 --seed 0
