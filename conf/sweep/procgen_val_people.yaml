# @package _global_
# People on the val offices (docs/safety.md): a person crossing each route of 10 val offices
# (env=procgen_val_dynamic, 3 paths, seed 0),
# where odg_people's tracker and yielding are chosen against odg_safe (no tracker) and mppi.
# A route the crossing does not fit (6 of the 30) is a failed cell with a one-line error.
# The reported people envs (randobs_dynamic, procgen_dynamic) are not run here.
#   python run.py -m +sweep=procgen_val_people hydra/launcher=joblib
#   python runners/mover_contacts.py multirun/procgen_val_people
sweep_name: procgen_val_people
hydra:
  sweeper:
    params:
      method: odg_safe,odg_people,mppi
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
