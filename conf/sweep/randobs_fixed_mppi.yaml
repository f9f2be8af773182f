# @package _global_
# MPPI on the randobs office with immovable post-map obstacles, 10 seeds x 3 paths (30 episodes),
# beside odg_safe's rows in docs/results/randobs_safe/: the safety issue's randobs_fixed target.
#   python run.py -m +sweep=randobs_fixed_mppi hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: randobs_fixed_mppi
hydra:
  sweeper:
    params:
      method: mppi
      env: randobs_fixed
      path: 1,2,3
      seed: range(0,10)
