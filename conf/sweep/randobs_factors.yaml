# @package _global_
# Which factor of sensors=realistic costs odg_people its randobs goals (issue 32, item 5): each
# factor alone (conf/sensors/onboard, overhead, calibration, actuation) at its realistic level,
# 10 seeds x 3 paths, beside the all-factor runs (docs/results/realistic_people/) and the ideal
# ones (docs/results/people_randobs/). A diagnosis of the reported env, not a choice: no
# parameter is set from it. 120 episodes.
#   python run.py -m +sweep=randobs_factors hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/variant_table.py multirun/randobs_factors --key sensors
sweep_name: randobs_factors
hydra:
  sweeper:
    max_batch_size: 100
    params:
      sensors: actuation,onboard,overhead,calibration
      method: odg_people
      env: randobs
      path: 1,2,3
      seed: range(0,10)
