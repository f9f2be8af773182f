# @package _global_
# Robustness to sensor error (issue 32): each factor of sensors=realistic alone (conf/sensors/
# onboard, overhead, calibration, actuation), at 0.5, 1 and 2 times its realistic level (level 0
# is the ideal run, +sweep=procgen's), the paper's four methods + odg_plus_geo + mppi, on 10 of
# the eval offices x 3 path kinds, seed 0: 4 x 3 x 6 x 10 x 3 = 2,160 episodes (about 9 h on 2
# cores; order: the factor varies slowest, so a stopped run leaves whole factors). Choose any
# parameter on +sweep=robustness_val (the val offices), never here.
#   python run.py -m +sweep=robustness hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/robustness_figure.py multirun/robustness      # SR and CR against each level, with CIs
# Three methods alone at 1x and 2x (docs/results/robustness/; docs/sensors.md has the three commands):
#   python run.py -m +sweep=robustness method=odg_plus_geo sensors.scale=1,2 hydra/launcher=joblib hydra.launcher.n_jobs=2   (and mppi, odg_full)
# The 0.5x level, one method at a time (a single level needs choice()):
#   python run.py -m +sweep=robustness method=<m> "sensors.scale=choice(0.5)" sweep_name=robustness_half_<m> hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: robustness
hydra:
  sweeper:
    max_batch_size: 100
    params:
      sensors: onboard,overhead,calibration,actuation
      sensors.scale: 0.5,1,2
      method: mppi,odg_plus_geo,odg_full,odg_noca,navidiffusor,nomad
      env: procgen
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
