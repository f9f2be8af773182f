# @package _global_
# odg_people replanning when its route ahead is blocked (replanner.blocked_ahead_m; Nav2's
# IsPathValid; odg/planning/replan.py), not only on a stall (6 s without 0.3 m of progress) or a
# sustained fallback. The counted cause it answers (docs/safety.md): every missed randobs goal of
# odg_people (the reseeded path 2 seeds 3-4; randobs_dynamic path 2, 7 of 10) is a stall replan
# at 15.5-17 s that leaves the detour no slack. A probe on two reseeded episodes and on
# randobs_dynamic (reported scenes, traced, not chosen on) took the near side early and reached
# the goal; the lookahead is chosen here, on val only.
# Three variants (1, 2, 3 m; the BEV and the replanner's marks reach 3 m), each on four val sets,
# against the shipped odg_people's runs of the same episodes (docs/results/tracker_val/, max_age_s 3.0):
#   python run.py -m +sweep=blocked_val hydra/launcher=joblib hydra.launcher.n_jobs=2                                          # A: 72 people val routes
#   python run.py -m +sweep=blocked_val env=procgen_val_corner_dynamic path=2,3 sweep_name=blocked_val_corner_people hydra/launcher=joblib hydra.launcher.n_jobs=2  # B: 54 corner val routes with a person
#   python run.py -m +sweep=blocked_val env=procgen_val seed=0 sweep_name=blocked_val_static hydra/launcher=joblib hydra.launcher.n_jobs=2                   # C: 30 val routes, no person
#   python run.py -m +sweep=blocked_val env=procgen_val_corner path=2,3 seed=0 sweep_name=blocked_val_corner hydra/launcher=joblib hydra.launcher.n_jobs=2   # D: 20 corner val routes, no person
# Rule, fixed before the run: a variant passes if (i) with a person, pooled over A and B (126;
# shipped SR 116, 18 runs touching the person), the runs touching the person do not rise (<= 18),
# the pooled SR does not fall (>= 116) and SR on A stays >= 0.90; and (ii) without a person, C and
# D keep SR >= 0.95 and CR <= 0.05. Of the variants that pass, the one with the highest SR pooled
# over A-D (176 episodes) is kept; ties go to fewer runs touching the person, then to the shorter
# lookahead. If none passes, nothing changes.
sweep_name: blocked_val
hydra:
  sweeper:
    params:
      method: odg_people
      +replanner.blocked_ahead_m: 1.0,2.0,3.0
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0,1,2
