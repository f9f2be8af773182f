# @package _global_
# Choosing the detour (docs/safety.md): the val offices with each post-map obstacle at a corner of
# its route (env=procgen_val_corner), the two corner paths (kinds 2 and 3), 10 offices, seed 0:
# odg_plus_geo (closing marks) against odg_safe (seen marks) and mppi, 60 episodes. The reported
# envs (randobs, randobs_fixed, procgen eval) are not run here.
#   python run.py -m +sweep=procgen_val_corner hydra/launcher=joblib
sweep_name: procgen_val_corner
hydra:
  sweeper:
    params:
      method: odg_plus_geo,odg_safe,mppi
      env: procgen_val_corner
      env.seed: range(0,10)
      path: 2,3
      seed: 0
