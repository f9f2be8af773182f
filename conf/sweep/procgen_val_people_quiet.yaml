# @package _global_
# Choosing odg_people's memory.movers.quiet_s on the val offices (docs/safety.md): the edge cells
# of a static obstacle flicker between floor and obstacle as the viewpoint moves and read as
# dynamic, so the tracker sees phantom movers beside post-map boxes; quiet_s asks that a dynamic
# cell held no obstacle for that long before. With a person crossing each route
# (env=procgen_val_dynamic) and without one (env=procgen_val), 10 offices x 3 paths, seed 0; the
# shipped setting without quiet_s is procgen_val_people/shipped/, and the corner val offices are
# +sweep=procgen_val_corner_people.
#   python run.py -m +sweep=procgen_val_people_quiet hydra/launcher=joblib
sweep_name: procgen_val_people_quiet
hydra:
  sweeper:
    params:
      method: odg_people
      ++memory.movers.quiet_s: 1.0,2.0
      ++replanner.repeat_block_m: "null"   # as these ran, before odg_people shipped it
      env: procgen_val_dynamic,procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
