# @package _global_
# MPPI on randobs with the post-map obstacles re-drawn per episode (30 scenes: 10 seeds x 3
# paths), the same scenes as +sweep=randobs_reseed (docs/results/randobs_reseed/).
#   python run.py -m +sweep=randobs_reseed_mppi hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: randobs_reseed_mppi
env:
  post_map_obstacles:
    reseed_per_episode: true
hydra:
  sweeper:
    params:
      method: mppi
      env: randobs
      path: 1,2,3
      seed: range(0,10)
