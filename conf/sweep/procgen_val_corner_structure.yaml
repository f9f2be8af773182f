# @package _global_
# odg_people with replanner.skip_structure (no marks within two cells of M's walls and furniture)
# on the corner val offices with a person (env=procgen_val_corner_dynamic, 54 episodes) and
# without one (env=procgen_val_corner, paths 2-3, seed 0: 20 episodes), beside
# +sweep=procgen_val_corner_people_dynamic and the shipped corner rows (docs/safety.md).
#   python run.py -m +sweep=procgen_val_corner_structure hydra/launcher=joblib
#   python run.py -m +sweep=procgen_val_corner_structure env=procgen_val_corner seed=0 hydra/launcher=joblib
sweep_name: procgen_val_corner_structure
hydra:
  sweeper:
    params:
      method: odg_people
      +replanner.skip_structure: true
      env: procgen_val_corner_dynamic
      env.seed: range(0,10)
      path: 2,3
      seed: 0,1,2
