# @package _global_
# The people val offices with three crossings per route (docs/safety.md): env=procgen_val_dynamic,
# 10 val offices x 3 paths x seeds 0-2 (the episode seed draws the crossing), 72 episodes where
# the crossing fits; 3x the contacts of +sweep=procgen_val_people for choosing odg_people's
# caution. Variants by command line, e.g.
#   python run.py -m +sweep=procgen_val_people_seeds method=odg_people +memory.tall_renew=false,true hydra/launcher=joblib
#   python run.py -m +sweep=procgen_val_people_seeds method=odg_people execution.caution_m=3.0 sweep_name=procgen_val_people_seeds_caution3 hydra/launcher=joblib
sweep_name: procgen_val_people_seeds
hydra:
  sweeper:
    params:
      method: odg_people
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0,1,2
