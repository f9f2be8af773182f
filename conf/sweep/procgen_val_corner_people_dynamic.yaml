# @package _global_
# odg_people with and without replanner.skip_dynamic on the corner val offices with a person
# (env=procgen_val_corner_dynamic): 10 val offices x the two corner paths x seeds 0-2 (the episode
# seed draws the crossing), 60 routes per variant where the crossing fits (docs/safety.md).
#   python run.py -m +sweep=procgen_val_corner_people_dynamic hydra/launcher=joblib
sweep_name: procgen_val_corner_people_dynamic
hydra:
  sweeper:
    params:
      method: odg_people
      +replanner.skip_dynamic: false,true
      env: procgen_val_corner_dynamic
      env.seed: range(0,10)
      path: 2,3
      seed: 0,1,2
