# @package _global_
# Attribution of the v1 -> v10 swap: NaviDiffusor of +sweep=procgen rerun with the first
# checkpoint (policy=nomad_sim_v1) on the code of the swap: 30 offices x 3 paths = 90 episodes
# (docs/results/v1_rerun/procgen/).
#   python run.py -m +sweep=v1_rerun_procgen hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/procgen_v1
defaults:
  - override /policy: nomad_sim_v1
sweep_name: procgen_v1
hydra:
  sweeper:
    params:
      method: navidiffusor
      env: procgen
      env.seed: range(0,30)
      path: 1,2,3
      seed: 0
