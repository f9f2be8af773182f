# @package _global_
# Odometry-noise robustness (beyond the paper, which assumes the odometry pose of §3.3.1 exact):
# the four methods on Env-RandObs, paths 1-3, seeds 0-1, at four noise levels = 96 episodes.
# The reported run (docs/results/odometry_noise/) used the first checkpoint, so this sweep pins it;
# drop the policy line to run the default (v10).
#   python run.py -m +sweep=odometry_noise hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/odometry_figure.py multirun/odometry_noise
# One knob k scales the whole noise model (odg/sim/odometry.py): per episode (drawn once from
# the seed), a distance scale error of std k (translation error std k per metre travelled), a
# rotation scale error of std k (heading error std k per radian turned) and a heading drift of
# std k rad per metre travelled; they hold at any physics rate (tests/test_odometry.py). Range: k = 0 is the paper's exact pose; k = 0.02 (2 % of distance, ~1.1 deg/m) is
# typical of calibrated wheel odometry on hard office floors (UMBmark-style tests report errors
# of a few per cent of the distance travelled, Borenstein & Feng 1996); k = 0.05 (5 %, ~2.9
# deg/m) is uncalibrated or worn wheels; k = 0.1 (10 %, ~5.7 deg/m) is wheel slip on carpet or
# pushing obstacles, a worst case. A single episode at one level:
#   python run.py +sweep=odometry_noise odometry_noise_level=0.05 method=odg_full env=randobs
defaults:
  - override /policy: nomad_sim_v1
sweep_name: odometry_noise
odometry_noise_level: 0.0
episode:
  odometry_noise:
    trans_frac_std: ${odometry_noise_level}
    rot_frac_std: ${odometry_noise_level}
    yaw_drift_std: ${odometry_noise_level}
hydra:
  sweeper:
    params:
      method: navidiffusor,odg_noca,odg_full,odg_plus
      env: randobs
      path: 1,2,3
      seed: 0,1
      odometry_noise_level: 0.0,0.02,0.05,0.1
