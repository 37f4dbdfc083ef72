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
    rounds: 4
    episodes_per_round: 60
    beta0: 0.5
    beta_decay: 0.5
expert_dataset:
  path: /root/.cache/legjump/expert/c6ecd9eb10fafd8097f7.npz
  cached: true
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
  wall_time_s: 30.5
budget:
  expert_episodes: 1500
  labelled_states: 2605
  wall_time_s: 30.5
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
command: /work/wt-agents-run/agents/cli.py imitate --method bc --episodes 1500 --out
  /work/scratch-agents/bc_1500 --jobs 2 --seed 0
