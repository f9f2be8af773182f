# @package _global_
# hidden_val's caution test with a wider reach of M's structure: memory.hidden_max_m 1.0 and
# memory.structure_m 0.3 (odg/mapping/obstacle_memory.py). hidden_val left 255 caution steps on
# its 60 realistic val episodes with no person; on a traced one (procgen_val_corner_2 path 3) the
# hidden cells left lie 0.15-0.25 m from M's walls and furniture, with a pose error of 0.12-0.3 m,
# just beyond the default reach (two cells, 0.1 m). The same 60 realistic val episodes with both;
# with a person, the 72 people val episodes (procgen_val_people_seeds) with and without both:
#   python run.py -m +sweep=hidden_val_structure hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=procgen_val_people_seeds method=odg_people +memory.hidden_max_m=1.0 +memory.structure_m=0.3 sweep_name=hidden_val_structure_people_on hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=procgen_val_people_seeds method=odg_people sweep_name=hidden_val_structure_people_off hydra/launcher=joblib hydra.launcher.n_jobs=2
# Rule, fixed before the run (hidden_val's): kept, as a setting for a drive whose odometry drifts,
# if (i) over the 60 realistic episodes SR is no lower and CR no higher than without (narrow_val's
# runs; each by more than 1 episode), (ii) on the 72 people val episodes MCR is no higher and SR
# no lower than without (each by more than 1 episode), and (iii) the caution steps on the 60
# realistic episodes fall by at least half (409 without).
sweep_name: hidden_val_structure
defaults:
  - override /sensors: realistic
hydra:
  sweeper:
    max_batch_size: 100
    params:
      +memory.hidden_max_m: 1.0
      +memory.structure_m: 0.3
      method: odg_people
      env: procgen_val,procgen_val_corner
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
