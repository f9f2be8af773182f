# @package _global_
# Choosing odg_safe's BEV margin (docs/safety.md) on the corner val offices of
# +sweep=procgen_val_corner: the BEV inflates obstacles by robot radius + margin, so a 0.6 m gap
# beside a corner obstacle leaves the robot's centre a channel of 0.6 - 2 (0.17 + margin) m,
# 0.16 m at the default 0.05, which straight rays with rails at +-0.08 m cannot enter. Margins
# 0.0 and 0.025 beside the 0.05 of +sweep=procgen_val_corner; 40 episodes.
#   python run.py -m +sweep=procgen_val_corner_margin hydra/launcher=joblib
sweep_name: procgen_val_corner_margin
hydra:
  sweeper:
    params:
      method: odg_safe
      mapper.bev.margin: 0.0,0.025
      env: procgen_val_corner
      env.seed: range(0,10)
      path: 2,3
      seed: 0
