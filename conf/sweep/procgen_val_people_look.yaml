# @package _global_
# Choosing odg_people's look-around and tall threshold on the val offices (docs/safety.md), after
# +sweep=procgen_val_people_caution chose caution_v 0.1 with the tall rule: a turn on the spot
# before driving (execution.look_around) and the height that marks a point tall
# (mapper.bev.tall_m 0.9 or 1.0; the onboard camera sees 1.0 m only beyond ~2.3 m), with a person
# crossing each route (env=procgen_val_dynamic) and without one (env=procgen_val), 10 offices x
# 3 paths, seed 0.
#   python run.py -m +sweep=procgen_val_people_look hydra/launcher=joblib
sweep_name: procgen_val_people_look
hydra:
  sweeper:
    params:
      method: odg_people
      execution.look_around: true,false
      mapper.bev.tall_m: 0.9,1.0
      env: procgen_val_dynamic,procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
