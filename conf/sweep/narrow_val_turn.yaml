# @package _global_
# The narrow tier with its heading turned to on the spot (execution.narrow_turn_deg 10): narrow_val's
# gain 0.3 arm cost more contacts than it saved (SR 117 -> 119 of 120, CR 7 -> 9; the contacts are
# the body's arc toward the gap's side as the robot turns into it). The same 120 val episodes with
# the turn; compared with narrow_val's arm without the tier, by narrow_val's rule, fixed before the
# run: kept if SR is no lower and CR no higher (each by more than 1 episode), and it gains at least
# 2 successes or loses at least 2 collisions.
#   python run.py -m +sweep=narrow_val_turn hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: narrow_val_turn
hydra:
  sweeper:
    max_batch_size: 100
    params:
      +selector.narrow_gain_m: 0.3
      +execution.narrow_turn_deg: 10.0
      method: odg_people
      sensors: ideal,realistic
      env: procgen_val,procgen_val_corner
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
