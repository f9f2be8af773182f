# @package _global_
# Parameter choice on the `val` offices (see procgen_val.yaml): odg_plus_geo with Eq. 7's rails (±0.15 m) on val
# offices 0-19 x 3 path kinds = 60 episodes (docs/results/procgen_val/geo_rail0.15/). The three rail
# values were run to choose rail_offset (conf/selector/geodesic.yaml). Pins the first
# checkpoint, as the reported run.
#   python run.py -m +sweep=procgen_val_geo_rail015 hydra/launcher=joblib hydra.launcher.n_jobs=2
defaults:
  - override /policy: nomad_sim_v1
sweep_name: procgen_val_geo_rail015
selector:
  rail_offset: 0.15
hydra:
  sweeper:
    params:
      method: odg_plus_geo
      env: procgen_val
      env.seed: range(0,20)
      path: 1,2,3
      seed: 0
