# @package _global_
# odg_people with a person's unknown height counted (mapper.bev.clip_rows 1; odg/mapping/bev.py
# clip_lists, odg/mapping/obstacle_memory.py): an obstacle cell cut off by the onboard image's
# upper edge, never seen low, is a caution candidate once hidden, as a cell seen tall is. The
# counted cause it answers: on the eval offices with a person, 6 of odg_people's 12 contacts were
# with a person only ever seen from within ~2.3 m, where the view's upper edge is below tall_m
# (docs/safety.md); on the people val routes 5 of its 7 (seeds_shipped/mover_contacts.md).
# Val only, against the shipped odg_people's archived runs on the same episodes:
#   python run.py -m +sweep=clip_val hydra/launcher=joblib hydra.launcher.n_jobs=2                          # A: 72 people val (procgen_val_people/seeds_shipped)
#   python run.py -m +sweep=procgen_val_corner_people_dynamic +replanner.skip_dynamic=false +mapper.bev.clip_rows=1 sweep_name=clip_val_corner_people hydra/launcher=joblib hydra.launcher.n_jobs=2   # B: 54 (procgen_val_corner/people_dynamic)
#   python run.py -m +sweep=clip_val env=procgen_val sweep_name=clip_val_static hydra/launcher=joblib hydra.launcher.n_jobs=2 'seed=0'        # C1: 30 (procgen_val_people/static_shipped)
#   python run.py -m +sweep=clip_val env=procgen_val_corner path=2,3 sweep_name=clip_val_corner hydra/launcher=joblib hydra.launcher.n_jobs=2 'seed=0'   # C2: 20 (procgen_val_corner/people_quiet1.0_block0.5)
# Rule, fixed before the run (odg_people's own, in its order): kept if (i) without a person the val
# offices keep SR >= 0.95 and CR <= 0.05 (C1) and the corner val offices SR >= 0.95 and CR <= 0.05
# (C2; shipped 0.95 / 0.05), and (ii) with a person the contacts pooled over A and B fall by at
# least 2 (shipped 7 + 13 = 20 of 126), with SR >= 0.90 on A and the pooled SR lower by at most
# one episode.
sweep_name: clip_val
hydra:
  sweeper:
    params:
      method: odg_people
      +mapper.bev.clip_rows: 1
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0,1,2
