# @package _global_
# The detour's baselines on the corner val offices (docs/safety.md): each post-map obstacle at a
# corner of its route (env=procgen_val_corner), the two corner paths (kinds 2 and 3), 10 offices,
# seed 0: odg_plus_geo and mppi, 40 episodes (docs/results/procgen_val_corner/methods/). odg_safe's
# runs there: +sweep=procgen_val_corner_margin. The reported envs are not run here.
#   python run.py -m +sweep=procgen_val_corner hydra/launcher=joblib
sweep_name: procgen_val_corner
hydra:
  sweeper:
    params:
      method: odg_plus_geo,mppi
      env: procgen_val_corner
      env.seed: range(0,10)
      path: 2,3
      seed: 0
