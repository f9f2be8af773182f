# @package _global_
# Immovable post-map obstacles (beyond the paper): Env-RandObs with its obstacles fixed
# (conf/env/randobs_fixed.yaml, mass 0): odg_full, odg_plus and odg_plus_geo, 3 paths x 5 seeds
# = 45 episodes. The reported run (docs/results/randobs_fixed/) used the first checkpoint, so
# this sweep pins it; drop the policy line to run the default (v10).
#   python run.py -m +sweep=randobs_fixed hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/randobs_fixed --reference odg_plus_geo
defaults:
  - override /policy: nomad_sim_v1
sweep_name: randobs_fixed
hydra:
  sweeper:
    params:
      method: odg_full,odg_plus,odg_plus_geo
      env: randobs_fixed
      path: 1,2,3
      seed: range(0,5)
