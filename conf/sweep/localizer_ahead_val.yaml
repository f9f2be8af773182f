# @package _global_
# The map localizer (localizer=map, chosen on val for odg_plus_geo by +sweep=localizer_val) checked
# for odg_people_ahead on the same val offices (10 x 3 path kinds, seed 0), with and without it,
# under every realistic factor (60 episodes) and under the drive at twice its realistic error
# (60 more, the second command). The sensed plan clears a noise cell under the robot at the start
# in both (odg/planning/global_planner.py footprint_cleared). Rule, fixed before the run (the
# localizer_val rule): localizer=map is the setting for odg_people_ahead with sensors that err if
# SR with it is no lower and CR no higher, each by more than 1 episode of 30, in each of the two
# sensor settings. Then, and only then, it is the row reported on randobs and the eval offices.
#   python run.py -m +sweep=localizer_ahead_val hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=localizer_ahead_val sensors=actuation sensors.scale=2 sweep_name=localizer_ahead_val_drive2 hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/localizer_ahead_val --ci
sweep_name: localizer_ahead_val
hydra:
  sweeper:
    max_batch_size: 100
    params:
      sensors: realistic
      localizer: none,map
      method: odg_people_ahead
      env: procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
