# @package _global_
# odg_safe on the reported randobs scenes (docs/safety.md), after its choices on the val offices:
# 10 seeds x 3 paths, as paper_n10 runs odg_plus_geo, and randobs_fixed (immovable obstacles).
#   python run.py -m +sweep=randobs_safe hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: randobs_safe
hydra:
  sweeper:
    params:
      method: odg_safe
      env: randobs,randobs_fixed
      path: 1,2,3
      seed: range(0,10)
