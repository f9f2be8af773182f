# @package _global_
# The classical baseline on the procedural benchmark: method=mppi on the 30 `eval` offices x 3
# path kinds = 90 episodes (~8 min with one worker). Reported merged with the first checkpoint's
# procgen sweep (docs/results/archive/v1/procgen/); mppi runs no policy, and this sweep pins the
# first checkpoint only so that its config is the reported one.
#   python run.py -m +sweep=procgen_mppi hydra/launcher=joblib hydra.launcher.n_jobs=2
defaults:
  - override /policy: nomad_sim_v1
sweep_name: procgen_mppi
hydra:
  sweeper:
    params:
      method: mppi
      env: procgen
      env.seed: range(0,30)
      path: 1,2,3
      seed: 0
