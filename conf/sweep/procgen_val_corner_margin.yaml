# @package _global_
# Choosing odg_safe's BEV margin (docs/safety.md) on the corner val offices of
# +sweep=procgen_val_corner. The BEV inflates obstacles by robot radius + margin, so a 0.6 m gap
# beside a corner obstacle leaves the robot's centre 0.6 - 2 (0.17 + margin) m: 0.16 m at
# odg_plus_geo's 0.05, which straight rays with rails at +-0.08 m cannot enter. 20 episodes per
# margin (docs/results/procgen_val_corner/safe_margin0.05/, safe_margin0.025/); margin 0.0 was run
# too and gave the same 20 episodes as 0.025, trajectory for trajectory (at 5 cm cells both
# inflation discs are the 57-cell one), so it is not archived.
#   python run.py -m +sweep=procgen_val_corner_margin hydra/launcher=joblib
sweep_name: procgen_val_corner_margin
hydra:
  sweeper:
    params:
      method: odg_safe
      memory.static_map: 'true'   # as odg_safe was when its margin was chosen (the layer is off since)
      mapper.bev.margin: 0.05,0.025
      env: procgen_val_corner
      env.seed: range(0,10)
      path: 2,3
      seed: 0
