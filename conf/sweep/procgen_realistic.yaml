# @package _global_
# Realistic sensors (conf/sensors/realistic.yaml) on the procedural benchmark: the robustness
# sweep's six methods (the paper's four, odg_plus_geo, mppi) on its 10 eval offices (env.seed
# 0-9, never a val or training room) x 3 path kinds, seed 0 = 180 episodes. The ideal rows are
# those offices' episodes in docs/results/procgen/ (mppi: docs/results/archive/v1/procgen/).
#   python run.py -m +sweep=procgen_realistic hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/procgen_realistic --ci
sweep_name: procgen_realistic
defaults:
  - override /sensors: realistic
hydra:
  sweeper:
    params:
      method: mppi,odg_plus_geo,odg_full,odg_noca,navidiffusor,nomad
      env: procgen
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
