# @package _global_
# The drive's latency compensated (execution.compensate_latency, odg/control/execution.py) chosen
# on the val offices under sensors=realistic: odg_people with and without it on the val offices
# and the corner val offices (10 each x 3 path kinds, seed 0), 120 episodes. Under ideal sensors
# the latency is 0 and the option changes nothing. Rule, fixed before the run: the option is kept
# in odg_people if, over the 60 val episodes, SR with it is no lower and CR no higher than without
# (each by more than 1 episode), and it gains at least 2 successes or loses at least 2 collisions.
#   python run.py -m +sweep=latency_val hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/variant_table.py multirun/latency_val --key execution.compensate_latency
sweep_name: latency_val
defaults:
  - override /sensors: realistic
hydra:
  sweeper:
    max_batch_size: 100
    params:
      +execution.compensate_latency: false,true
      method: odg_people
      env: procgen_val,procgen_val_corner
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
