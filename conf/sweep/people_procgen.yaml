# @package _global_
# People on the eval offices (docs/safety.md): a person crossing each route of the 30 offices of
# the procedural benchmark (env=procgen_dynamic; a route the crossing does not fit is a failed
# cell, not an episode), 3 paths, seed 0, for odg_people, odg_full and mppi (the paired baselines), and
# odg_people on the same offices without a person (env=procgen).
#   python run.py -m +sweep=people_procgen hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_procgen method=odg_people env=procgen hydra/launcher=joblib hydra.launcher.n_jobs=2   # no person
sweep_name: people_procgen
hydra:
  sweeper:
    params:
      method: odg_people,odg_full,mppi
      env: procgen_dynamic
      env.seed: range(0,30)
      path: 1,2,3
      seed: 0
