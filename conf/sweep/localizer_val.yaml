# @package _global_
# The map localizer (conf/localizer/map.yaml, odg/mapping/map_localization.py) chosen on the val
# offices (10 x 3 path kinds, seed 0): odg_plus_geo with and without it under every realistic
# factor and under ideal sensors (where it can only err), 120 episodes; and under the drive at
# twice its realistic error (the factor that costs odg_plus_geo most on the robustness sweep),
# 60 more with the second command. Rule, fixed before the run: localizer=map is the recommended
# setting for sensors that err if SR with it is no lower and CR no higher (each by more than 1
# episode of 30) in each of the three sensor settings. Between variants that pass (localizer.
# confirm_m=0.1, sweep_name=localizer_val_confirm, was added after the first run showed a 0.30 m
# false match under ideal sensors; rule fixed before its run): the higher SR at 2x drive error,
# on a tie the smaller largest pose error under ideal sensors.
#   python run.py -m +sweep=localizer_val hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=localizer_val sensors=actuation sensors.scale=2 hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/localizer_val --ci
sweep_name: localizer_val
hydra:
  sweeper:
    max_batch_size: 100
    params:
      sensors: realistic,ideal
      localizer: none,map
      method: odg_plus_geo
      env: procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
