# @package _global_
# Realistic sensors (issue 32; conf/sensors/realistic.yaml) on the randobs office, 10 seeds x
# 3 paths: the paper's four methods (claims 1, 2 and 4 rechecked) and the three beyond the paper,
# beside their ideal-sensor runs (paper_n10/, randobs_safe/, randobs_mppi/). 210 episodes.
#   python run.py -m +sweep=randobs_realistic hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: randobs_realistic
defaults:
  - override /sensors: realistic
hydra:
  sweeper:
    params:
      method: mppi,odg_safe,odg_plus_geo,odg_full,odg_noca,navidiffusor,nomad
      env: randobs
      path: 1,2,3
      seed: range(0,10)
