# @package _global_
# +sweep=robustness on the val offices (issue 32): the same grid (each factor of
# sensors=realistic alone at 0.5, 1 and 2 times its level, six methods, 10 offices x 3 path
# kinds, seed 0: 2,160 episodes), on the offices where parameters are chosen; the eval offices'
# run (+sweep=robustness) is only reported.
#   python run.py -m +sweep=robustness_val hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: robustness_val
hydra:
  sweeper:
    max_batch_size: 100
    params:
      sensors: onboard,overhead,calibration,actuation
      sensors.scale: 0.5,1,2
      method: mppi,odg_plus_geo,odg_full,odg_noca,navidiffusor,nomad
      env: procgen_val
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
