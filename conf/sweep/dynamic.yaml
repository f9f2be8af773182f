# @package _global_
# Moving obstacles (beyond the paper): the methods on Env-RandObs with a person walking
# across the planned route (conf/env/randobs_dynamic.yaml): 7 methods (the six learned ones and
# the classical mppi) x 3 paths x 3 seeds = 63 episodes. Tables add MCR (share of episodes
# touching a moving obstacle) and MClr. (closest approach to it, m) beside CR.
# The reported run (docs/results/dynamic/) used the first checkpoint, so this sweep pins it;
# drop the policy line to run the default (v10).
#   python run.py -m +sweep=dynamic hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/dynamic --ci --reference odg_plus_geo
defaults:
  - override /policy: nomad_sim_v1
sweep_name: dynamic
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor,odg_noca,odg_full,odg_plus,odg_plus_geo,mppi
      env: randobs_dynamic
      path: 1,2,3
      seed: 0,1,2
