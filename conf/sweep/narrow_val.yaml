# @package _global_
# The geodesic selector's narrow tier (selector.narrow_gain_m, odg/selection/geodesic.py) chosen on
# the val offices: odg_people with and without it (gain 0.3 m, the centre ray alone), on the val
# offices and the corner val offices (10 each x 3 path kinds, seed 0), under ideal and realistic
# sensors: 240 episodes. Rule, fixed before the run: the tier is kept in odg_people if, over the
# 120 val episodes, SR with it is no lower and CR no higher than without (each by more than 1
# episode), and it gains at least 2 successes or loses at least 2 collisions.
#   python run.py -m +sweep=narrow_val hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/variant_table.py multirun/narrow_val --key selector.narrow_gain_m
sweep_name: narrow_val
hydra:
  sweeper:
    max_batch_size: 100
    params:
      +selector.narrow_gain_m: null,0.3
      method: odg_people
      sensors: ideal,realistic
      env: procgen_val,procgen_val_corner
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
