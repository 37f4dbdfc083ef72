algo: ppo
normalize: true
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
    rounds: 3
    episodes_per_round: 60
    beta0: 0.5
    beta_decay: 0.5
expert_dataset:
  path: /root/.cache/legjump/expert/a1724ef90a2db8fca4b4.npz
  cached: true
  planner_time_s: 1995.8
rounds:
- round: 0
  beta: 1.0
  episodes: 300
  samples: 527
  no_plan_states: 6
  untrained_val_mse: 0.334818
  val_mse: 0.089248
  train_mse: 0.033644
  best_epoch: 113
  heldout_success_rate: 0.95
  expert_success_rate: 0.95
  wall_time_s: 24.4
- round: 1
  beta: 0.5
  episodes: 360
  samples: 640
  no_plan_states: 13
  untrained_val_mse: 0.342877
  val_mse: 0.071882
  train_mse: 0.039579
  best_epoch: 113
  heldout_success_rate: 0.9
  expert_success_rate: 0.95
  wall_time_s: 228.7
- round: 2
  beta: 0.25
  episodes: 420
  samples: 745
  no_plan_states: 20
  untrained_val_mse: 0.336367
  val_mse: 0.076505
  train_mse: 0.038893
  best_epoch: 105
  heldout_success_rate: 0.925
  expert_success_rate: 0.95
  wall_time_s: 544.0
- round: 3
  beta: 0.125
  episodes: 480
  samples: 853
  no_plan_states: 26
  untrained_val_mse: 0.339081
  val_mse: 0.073233
  train_mse: 0.036367
  best_epoch: 119
  heldout_success_rate: 0.95
  expert_success_rate: 0.95
  wall_time_s: 919.3
budget:
  expert_episodes: 480
  labelled_states: 853
  wall_time_s: 919.3
python: 3.11.7
versions:
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.1.0
  numpy: 2.4.6
  legjump: 0.1.0
git_commit: 0805cf34d2b9f8cb8e9f1f6cde73373728cf6396
git_dirty: false
command: /work/wt-agents/agents/cli.py imitate --method dagger --rounds 3 --out /tmp/runs/dagger
  --jobs 2 --seed 0
