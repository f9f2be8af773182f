# @package _global_
# Moving obstacles (beyond the paper): the methods on Env-RandObs with a person walking
# across the planned route (conf/env/randobs_dynamic.yaml): 6 methods (the five learned ones and
# the classical mppi) x 3 paths x 3 seeds = 54
# episodes. Tables add MCR (share of episodes touching a moving obstacle) and MClr. (closest
# approach to it, m) beside CR.
#   python run.py -m +sweep=dynamic hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/dynamic
sweep_name: dynamic
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor,odg_noca,odg_full,odg_plus,mppi
      env: randobs_dynamic
      path: 1,2,3
      seed: 0,1,2
