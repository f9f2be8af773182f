# @package _global_
# odg_people with replanner.skip_tall (a person seen standing is not marked into M) on the corner
# val offices with a person (env=procgen_val_corner_dynamic):
# 10 val offices x the two corner paths x seeds 0-2, beside +sweep=procgen_val_corner_people_dynamic
# (skip_tall off) (docs/safety.md).
#   python run.py -m +sweep=procgen_val_corner_people_tall hydra/launcher=joblib
sweep_name: procgen_val_corner_people_tall
hydra:
  sweeper:
    params:
      method: odg_people
      +replanner.skip_tall: true
      env: procgen_val_corner_dynamic
      env.seed: range(0,10)
      path: 2,3
      seed: 0,1,2
