# @package _global_
# Parameter choice on the `val` offices (see procgen_val.yaml): odg_plus as shipped on val offices
# 0-19 x 3 path kinds = 60 episodes (docs/results/procgen_val/plus/). Pins the first checkpoint,
# as the reported run.
#   python run.py -m +sweep=procgen_val_plus hydra/launcher=joblib hydra.launcher.n_jobs=2
defaults:
  - override /policy: nomad_sim_v1
sweep_name: procgen_val_plus
hydra:
  sweeper:
    params:
      method: odg_plus
      env: procgen_val
      env.seed: range(0,20)
      path: 1,2,3
      seed: 0
