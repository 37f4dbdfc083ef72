algo: ppo
env_id: LegJump-v2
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
  path: /root/.cache/legjump/expert/1a359e8f3fdcc1a60c1d.npz
  cached: false
  planner_time_s: 295.1
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 538
  no_plan_states: 0
  untrained_val_mse: 0.326193
  val_mse: 0.108369
  train_mse: 0.040534
  best_epoch: 122
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 175.8
- round: 1
  beta: 0.5
  episodes: 360
  samples: 643
  no_plan_states: 5
  untrained_val_mse: 0.328201
  val_mse: 0.086261
  train_mse: 0.049717
  best_epoch: 103
  heldout_success_rate: 0.85
  expert_success_rate: 1.0
  wall_time_s: 225.5
- round: 2
  beta: 0.25
  episodes: 420
  samples: 758
  no_plan_states: 7
  untrained_val_mse: 0.33356
  val_mse: 0.079628
  train_mse: 0.044809
  best_epoch: 105
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 279.5
- round: 3
  beta: 0.125
  episodes: 480
  samples: 871
  no_plan_states: 13
  untrained_val_mse: 0.319971
  val_mse: 0.093222
  train_mse: 0.064407
  best_epoch: 111
  heldout_success_rate: 0.75
  expert_success_rate: 1.0
  wall_time_s: 334.1
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 988
  no_plan_states: 16
  untrained_val_mse: 0.31722
  val_mse: 0.095392
  train_mse: 0.062296
  best_epoch: 52
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 384.8
budget:
  expert_episodes: 540
  labelled_states: 988
  wall_time_s: 384.8
python: 3.11.7
versions:
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.2.0
  numpy: 2.4.6
  legjump: 0.1.0
git_commit: c7c3faae12c4104fbbbf951ccd0ab14074fbd7f1
git_dirty: false
command: /work/wt/s7/agents/cli.py imitate --method dagger --out /work/runs/v7-dagger-s2
  --jobs 2 --seed 2
