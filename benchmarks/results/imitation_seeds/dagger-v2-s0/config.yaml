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
  path: /root/.cache/legjump/expert/a9f2b1f22fae5d7ecec0.npz
  cached: false
  planner_time_s: 171.7
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 552
  no_plan_states: 0
  untrained_val_mse: 0.32089
  val_mse: 0.095728
  train_mse: 0.064752
  best_epoch: 54
  heldout_success_rate: 0.725
  expert_success_rate: 1.0
  wall_time_s: 112.2
- round: 1
  beta: 0.5
  episodes: 360
  samples: 671
  no_plan_states: 15
  untrained_val_mse: 0.3404
  val_mse: 0.100214
  train_mse: 0.058816
  best_epoch: 64
  heldout_success_rate: 0.85
  expert_success_rate: 1.0
  wall_time_s: 145.4
- round: 2
  beta: 0.25
  episodes: 420
  samples: 782
  no_plan_states: 24
  untrained_val_mse: 0.32114
  val_mse: 0.096829
  train_mse: 0.059878
  best_epoch: 57
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 189.9
- round: 3
  beta: 0.125
  episodes: 480
  samples: 901
  no_plan_states: 31
  untrained_val_mse: 0.320132
  val_mse: 0.078642
  train_mse: 0.048857
  best_epoch: 112
  heldout_success_rate: 0.95
  expert_success_rate: 1.0
  wall_time_s: 217.5
- round: 4
  beta: 0.0625
  episodes: 540
  samples: 1025
  no_plan_states: 35
  untrained_val_mse: 0.325154
  val_mse: 0.086582
  train_mse: 0.053807
  best_epoch: 80
  heldout_success_rate: 0.925
  expert_success_rate: 1.0
  wall_time_s: 257.5
budget:
  expert_episodes: 540
  labelled_states: 1025
  wall_time_s: 257.5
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
command: /work/wt/s7/agents/cli.py imitate --method dagger --out /work/runs/v7-dagger-s0
  --jobs 2 --seed 0
