# TD3 × 5 seeds (`legjump sweep configs/sweeps/td3-seeds.yaml --out runs/sweep`): one trial
# per seed, each an agent directory runs/sweep/td3-base-seedN. `--budget smoke` trains each
# for a few hundred jumps with a tiny held-out split: the whole sweep in minutes on 2 cores.
command: train
grid:
  algo: [td3]
  seed: [0, 1, 2, 3, 4]
settings:
  n_envs: 1                 # worker envs per trial = CPUs it takes (Tune fills the cluster)
  timesteps: 300000         # jumps per trial (the full budget)
budgets:
  smoke:
    timesteps: 300          # jumps: below TD3's learning_starts, a check that the sweep runs
    training: smoke-training.yaml
