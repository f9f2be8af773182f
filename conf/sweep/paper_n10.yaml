# @package _global_
# The paper protocol (§4.1.4) with 10 episode seeds instead of 3: 4 methods x 2 envs x 3 paths
# x 10 seeds = 240 episodes; enough for confidence intervals (runners/tables.py writes the CI
# and paired tables by default from n >= 5 per cell).
#   python run.py -m +sweep=paper_n10 hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/paper_n10
sweep_name: paper_n10
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor,odg_noca,odg_full
      env: noobs,randobs
      path: 1,2,3
      seed: range(0,10)
