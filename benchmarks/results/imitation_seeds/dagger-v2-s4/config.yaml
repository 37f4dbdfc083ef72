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
  path: /root/.cache/legjump/expert/687f9193275e57363281.npz
  cached: false
  planner_time_s: 257.0
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 541
  no_plan_states: 0
  untrained_val_mse: 0.327411
  val_mse: 0.081202
  train_mse: 0.029683
  best_epoch: 169
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 167.7
- round: 1
  beta: 0.5
  episodes: 360
  samples: 644
  no_plan_states: 8
  untrained_val_mse: 0.330204
  val_mse: 0.062148
  train_mse: 0.038854
  best_epoch: 143
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 207.9
- round: 2
  beta: 0.25
  episodes: 420
  samples: 751
  no_plan_states: 16
  untrained_val_mse: 0.328894
  val_mse: 0.082632
  train_mse: 0.052523
  best_epoch: 77
  heldout_success_rate: 0.975
  expert_success_rate: 1.0
  wall_time_s: 253.0
- round: 3
  beta: 0.125
  episodes: 480
  samples: 861
  no_plan_states: 18
  untrained_val_mse: 0.328948
  val_mse: 0.068519
  train_mse: 0.044724
  best_epoch: 296
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 296.3
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 977
  no_plan_states: 22
  untrained_val_mse: 0.332886
  val_mse: 0.100302
  train_mse: 0.050117
  best_epoch: 80
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 359.0
budget:
  expert_episodes: 540
  labelled_states: 977
  wall_time_s: 359.0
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
command: /work/wt/s7/agents/cli.py imitate --method dagger --out /work/runs/v7-dagger-s4
  --jobs 2 --seed 4
