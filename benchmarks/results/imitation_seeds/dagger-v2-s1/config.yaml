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
  path: /root/.cache/legjump/expert/8ec4c96335dcc3830dec.npz
  cached: false
  planner_time_s: 196.2
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 544
  no_plan_states: 0
  untrained_val_mse: 0.334124
  val_mse: 0.095197
  train_mse: 0.049886
  best_epoch: 89
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 122.8
- round: 1
  beta: 0.5
  episodes: 360
  samples: 649
  no_plan_states: 1
  untrained_val_mse: 0.326879
  val_mse: 0.0861
  train_mse: 0.051797
  best_epoch: 85
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 154.7
- round: 2
  beta: 0.25
  episodes: 420
  samples: 761
  no_plan_states: 2
  untrained_val_mse: 0.330765
  val_mse: 0.06459
  train_mse: 0.037352
  best_epoch: 125
  heldout_success_rate: 0.9
  expert_success_rate: 1.0
  wall_time_s: 183.5
- round: 3
  beta: 0.125
  episodes: 480
  samples: 870
  no_plan_states: 8
  untrained_val_mse: 0.335346
  val_mse: 0.084546
  train_mse: 0.041752
  best_epoch: 227
  heldout_success_rate: 0.875
  expert_success_rate: 1.0
  wall_time_s: 214.1
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 975
  no_plan_states: 16
  untrained_val_mse: 0.332715
  val_mse: 0.076509
  train_mse: 0.056236
  best_epoch: 71
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 238.5
budget:
  expert_episodes: 540
  labelled_states: 975
  wall_time_s: 238.5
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
command: /work/wt/s7/agents/cli.py imitate --method dagger --out /work/runs/v7-dagger-s1
  --jobs 2 --seed 1
