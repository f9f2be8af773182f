# @package _global_
# odg_people with the drive's latency compensated (execution.compensate_latency, chosen on
# +sweep=latency_val) under sensors=realistic on randobs (10 seeds x 3 paths); the same episodes
# without it are docs/results/realistic_people/. latency_procgen.yaml: the 10 eval offices of
# +sweep=procgen_realistic. With the map localizer (its runs without compensation:
# docs/results/localizer/): add localizer=map sweep_name=latency_map.
#   python run.py -m +sweep=latency hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=latency_procgen hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: latency
defaults:
  - override /sensors: realistic
execution:
  compensate_latency: true
hydra:
  sweeper:
    params:
      method: odg_people
      env: randobs
      path: 1,2,3
      seed: range(0,10)
