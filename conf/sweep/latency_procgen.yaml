# @package _global_
# odg_people with the drive's latency compensated under sensors=realistic on the 10 eval offices x
# 3 path kinds of +sweep=procgen_realistic (latency.yaml: randobs; the same episodes without it:
# docs/results/realistic_people/).
#   python run.py -m +sweep=latency_procgen hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: latency_procgen
defaults:
  - override /sensors: realistic
execution:
  compensate_latency: true
hydra:
  sweeper:
    params:
      method: odg_people
      env: procgen
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
