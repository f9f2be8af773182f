# @package _global_
# Replicates that are replicates (beyond the paper): Env-RandObs with its random post-map obstacles
# re-drawn for every episode from (random.seed, episode seed), same rules, so 10 seeds are 10
# scenes per path, not 10 reruns of one placement. The tables then bootstrap over episodes.
# 4 methods x 3 paths x 10 seeds = 120 episodes (docs/results/randobs_reseed/).
#   python run.py -m +sweep=randobs_reseed hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/randobs_reseed --reference odg_plus_geo
sweep_name: randobs_reseed
env:
  post_map_obstacles:
    reseed_per_episode: true
hydra:
  sweeper:
    params:
      method: odg_noca,odg_full,odg_plus,odg_plus_geo
      env: randobs
      path: 1,2,3
      seed: range(0,10)
