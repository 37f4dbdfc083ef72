algo: ppo
normalize: true
method: bc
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
  path: /root/.cache/legjump/expert/a1724ef90a2db8fca4b4.npz
  cached: false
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
  wall_time_s: 1251.9
budget:
  expert_episodes: 300
  labelled_states: 527
  wall_time_s: 1251.9
python: 3.11.7
versions:
  stable-baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.1.0
  numpy: 2.4.6
  legjump: 0.1.0
git_commit: dde830e171cd4558635194eb88326f5d87a846fd
git_dirty: true
command: /work/wt-agents/agents/cli.py imitate --method bc --out /tmp/runs/bc --jobs
  2 --seed 0
