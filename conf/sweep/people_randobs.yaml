# @package _global_
# People on the reported randobs scenes (docs/safety.md): a person crossing each route
# (env=randobs_dynamic, a new crossing per episode seed), 10 seeds x 3 paths, for odg_people
# (chosen on the val offices, +sweep=procgen_val_people_caution and _look), odg_safe (the same without the
# tracker and the caution), odg_full and mppi (the paired baselines), and odg_people without a
# person (env=randobs: the time cost of yielding, and the static targets).
#   python run.py -m +sweep=people_randobs hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_randobs method=odg_people env=randobs hydra/launcher=joblib hydra.launcher.n_jobs=2   # no person
#   python runners/mover_contacts.py multirun/people_randobs
sweep_name: people_randobs
hydra:
  sweeper:
    params:
      method: odg_people,odg_safe,odg_full,mppi
      env: randobs_dynamic
      path: 1,2,3
      seed: range(0,10)
