# @package _global_
# odg_people's mover tracker holding a person longer (memory.movers; odg/mapping/mover_tracking.py).
# The counted cause it answers: on the corner val offices with a person (env=procgen_val_corner_dynamic,
# 54 episodes, shipped 13 contacts), 4 contacts follow a confirmed track of the person lost 1.7-7.0 s
# before the onset (tracks expire max_age_s 1.0 s after the last sighting; the person walked on, out
# of view or unseen as dynamic) and 2 a person seen walking in 2 frames only, never confirmed
# (min_hits 3); docs/safety.md.
# Two variants, one parameter each, val only, against the shipped odg_people's archived runs of the
# same episodes:
#   python run.py -m +sweep=tracker_val method=odg_people memory.movers.max_age_s=3.0 sweep_name=tracker_val_age3 hydra/launcher=joblib hydra.launcher.n_jobs=2                      # A: 72 people val routes (procgen_val_people/seeds_shipped)
#   python run.py -m +sweep=tracker_val method=odg_people memory.movers.max_age_s=3.0 env=procgen_val_corner_dynamic path=2,3 sweep_name=tracker_val_corner_age3 hydra/launcher=joblib hydra.launcher.n_jobs=2   # B: 54 (procgen_val_corner/people_dynamic_skipdyn_off)
#   the same two with memory.movers.min_hits=2 (sweep_name=tracker_val_hits2, tracker_val_corner_hits2)
# Rule, fixed before the run (clip_val's, odg_people's own order): a variant is kept if (i) with a
# person the contacts pooled over A and B fall by at least 2 (shipped 7 + 13 = 20 of 126), SR on A
# stays >= 0.90 and the pooled SR is lower by at most one episode; then (ii) without a person, run
# only for a variant that passes (i): the val offices (env=procgen_val, seed 0, 30) and the corner
# val offices (env=procgen_val_corner, paths 2-3, 20) keep SR >= 0.95 and CR <= 0.05.
sweep_name: tracker_val
hydra:
  sweeper:
    params:
      method: odg_people
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0,1,2
