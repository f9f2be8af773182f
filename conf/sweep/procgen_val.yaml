# @package _global_
# Parameter choice (beyond the paper): the procedural benchmark on the `val` offices
# (env=procgen_val, disjoint from the `eval` offices of +sweep=procgen). Stage 1 of the choice of
# odg_plus's parameters: odg_noca, odg_full_guidance_only and odg_full on val offices 0-9 x 3 path
# kinds = 90 episodes (docs/results/procgen_val/methods/). The other stages: +sweep=procgen_val_plus_noreplan,
# procgen_val_plus, procgen_val_geo, procgen_val_geo_rail0, procgen_val_geo_rail015.
# The reported runs used the first checkpoint, so these sweeps pin it.
#   python run.py -m +sweep=procgen_val hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/procgen_val
defaults:
  - override /policy: nomad_sim_v1
sweep_name: procgen_val
hydra:
  sweeper:
    params:
      method: odg_noca,odg_full_guidance_only,odg_full
      env: procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
