# @package _global_
# odg_people_ahead's caution for every remembered obstacle off the overhead map, not only those seen
# tall (mapper.bev.tall_m null: odg/mapping/obstacle_memory.py's candidates are then every hidden
# remembered obstacle). The counted cause it answers (docs/safety.md, "The offices with a person,
# still missed, counted"): of the 19 val contacts with the person (18 runs; A + B below, the shipped lookahead),
# 13 had the robot at full speed with no caution in the 2 s before and no track; the eval count is
# the same (9 of 14). A person first seen within ~2 m is never tall to the onboard camera (its upper
# edge stays below tall_m = 0.9 m there), so the tall rule never marks them; a probe on six of those
# val contacts with every hidden obstacle a candidate kept off the person in 5 and ran out of time
# in 2 (the caution on for 57-85 % of the steps beside post-map boxes). This sweep measures that
# trade-off on the val sets, at two caution speeds:
#   python run.py -m +sweep=caution_val hydra/launcher=joblib hydra.launcher.n_jobs=2                                                  # A: 72 people val routes
#   python run.py -m +sweep=caution_val env=procgen_val_corner_dynamic path=2,3 sweep_name=caution_val_corner_people hydra/launcher=joblib hydra.launcher.n_jobs=2   # B: 54 corner val routes with a person
#   python run.py -m +sweep=caution_val env=procgen_val seed=0 sweep_name=caution_val_static hydra/launcher=joblib hydra.launcher.n_jobs=2        # C: 30 val routes, no person
#   python run.py -m +sweep=caution_val env=procgen_val_corner path=2,3 seed=0 sweep_name=caution_val_corner hydra/launcher=joblib hydra.launcher.n_jobs=2   # D: 20 corner val routes, no person
# Rule, fixed before the run (the issue's people target, on val): a variant passes if (i) with a
# person, pooled over A and B (126; odg_people_ahead 18 runs touching the person, SR 122), the runs
# touching the person are at most 6 (<= 0.05) and SR on each of A and B is >= 0.90; and (ii)
# without a person, C and D keep SR >= 0.95 and CR <= 0.05. Of the variants that pass, the fewest
# runs touching the person, then the higher SR over A-D, is kept as a new row and run on the
# reported sets. If none passes, nothing changes and the measured trade-off is reported.
sweep_name: caution_val
hydra:
  sweeper:
    params:
      method: odg_people_ahead
      mapper.bev.tall_m: "null"
      execution.caution_v: 0.1,0.2
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0,1,2
