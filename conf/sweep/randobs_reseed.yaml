# @package _global_
# Replicates that are replicates (beyond the paper): Env-RandObs with its random post-map obstacles
# re-drawn for every episode from (random.seed, episode seed), same rules, so 10 seeds are 10
# scenes per path, not 10 reruns of one placement. The tables then bootstrap over episodes.
#   python run.py -m +sweep=randobs_reseed hydra/launcher=joblib
sweep_name: randobs_reseed
env:
  post_map_obstacles:
    reseed_per_episode: true
hydra:
  sweeper:
    params:
      method: odg_noca,odg_full,odg_plus
      env: randobs
      path: 1,2,3
      seed: range(0,10)
