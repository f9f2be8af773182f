# @package _global_
# The paper protocol (§4.1.4): 4 methods x 2 envs x 3 paths x 3 seeds = 72 episodes.
#   python run.py -m +sweep=paper                      (sequential, resumable)
#   python run.py -m +sweep=paper hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: paper
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor,odg_noca,odg_full
      env: noobs,randobs
      path: 1,2,3
      seed: 0,1,2
