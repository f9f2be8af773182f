# @package _global_
# Parameter choice on the `val` offices (see procgen_val.yaml): odg_plus without its replanner
# (replanner=none) on val offices 0-9 x 3 path kinds = 30 episodes
# (docs/results/procgen_val/plus_noreplan/). Pins the first checkpoint, as the reported run.
#   python run.py -m +sweep=procgen_val_plus_noreplan hydra/launcher=joblib hydra.launcher.n_jobs=2
defaults:
  - override /policy: nomad_sim_v1
sweep_name: procgen_val_plus_noreplan
hydra:
  sweeper:
    params:
      method: odg_plus
      replanner: none
      env: procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
