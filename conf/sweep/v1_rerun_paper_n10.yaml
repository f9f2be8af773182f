# @package _global_
# Attribution of the v1 -> v10 swap: NoMaD and NaviDiffusor of +sweep=paper_n10 rerun with the
# first checkpoint (policy=nomad_sim_v1) on the code of the swap, beside the v10 sweep:
# 2 methods x 2 envs x 3 paths x 10 seeds = 120 episodes (docs/results/v1_rerun/paper_n10/).
#   python run.py -m +sweep=v1_rerun_paper_n10 hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/paper_n10_v1
defaults:
  - override /policy: nomad_sim_v1
sweep_name: paper_n10_v1
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor
      env: noobs,randobs
      path: 1,2,3
      seed: range(0,10)
