# @package _global_
# Several overhead cameras (beyond the paper): the paper's four methods in the 18 x 5.2 m corridor
# office seen by three ceiling cameras whose grids are fused (conf/env/corridor.yaml):
# 4 methods x 3 paths x 2 seeds = 24 episodes (~3 min with 2 joblib workers).
# The reported run (docs/results/corridor/) used the first checkpoint, so this sweep pins it;
# drop the policy line to run the default (v10).
#   python run.py -m +sweep=corridor hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/corridor
defaults:
  - override /policy: nomad_sim_v1
sweep_name: corridor
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor,odg_noca,odg_full
      env: corridor
      path: 1,2,3
      seed: 0,1
