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
method: bc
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
  cached: true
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
  wall_time_s: 5.2
budget:
  expert_episodes: 300
  labelled_states: 538
  wall_time_s: 5.2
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
command: /work/wt/s7/agents/cli.py imitate --method bc --out /work/runs/v7-bc-s2 --jobs
  2 --seed 2
