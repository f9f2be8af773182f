# @package _global_
# Choosing odg_people's caution on the val offices (docs/safety.md): the speed cap beside hidden
# obstacles (execution.caution_v) and whether only obstacles seen tall count (mapper.bev.tall_m;
# null: every remembered obstacle off the map), with a person crossing each route
# (env=procgen_val_dynamic) and without one (env=procgen_val), 10 offices x 3 paths, seed 0.
#   python run.py -m +sweep=procgen_val_people_caution hydra/launcher=joblib
sweep_name: procgen_val_people_caution
hydra:
  sweeper:
    params:
      method: odg_people
      execution.caution_v: 0.1,0.2
      mapper.bev.tall_m: 1.0,null
      env: procgen_val_dynamic,procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
