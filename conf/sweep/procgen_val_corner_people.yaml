# @package _global_
# odg_people on the corner val offices (docs/safety.md): each post-map obstacle at a corner of its
# route (env=procgen_val_corner), the two corner paths, 10 offices, seed 0; with and without the
# look around (the turn on the spot costs 3.5 s of each budget), 40 episodes. The quiet_s choice:
#   python run.py -m +sweep=procgen_val_corner_people execution.look_around=true ++memory.movers.quiet_s=1.0,2.0 ++replanner.repeat_block_m=null,0.5 sweep_name=procgen_val_corner_people_quiet hydra/launcher=joblib
#   python run.py -m +sweep=procgen_val_corner_people ++memory.movers.quiet_s=null ++replanner.repeat_block_m=null hydra/launcher=joblib   # the first odg_people
sweep_name: procgen_val_corner_people
hydra:
  sweeper:
    params:
      method: odg_people
      execution.look_around: true,false
      env: procgen_val_corner
      env.seed: range(0,10)
      path: 2,3
      seed: 0
