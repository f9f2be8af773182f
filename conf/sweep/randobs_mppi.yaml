# @package _global_
# MPPI on randobs with ideal sensors, 10 seeds x 3 paths: the ideal row beside
# +sweep=randobs_realistic (the other methods' ideal rows are in paper_n10/ and randobs_safe/).
#   python run.py -m +sweep=randobs_mppi hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: randobs_mppi
hydra:
  sweeper:
    params:
      method: mppi
      env: randobs
      path: 1,2,3
      seed: range(0,10)
