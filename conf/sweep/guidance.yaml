# @package _global_
# Guidance sensitivity: w x eta of the direction cost for odg_full, both envs, all paths, episode
# seed 0: 3 x 3 cells x 2 envs x 3 paths = 54 episodes (docs/results/guidance/).
# The reported run used the first checkpoint, so this sweep pins it; drop the policy line to run
# the default (v10).
#   python run.py -m +sweep=guidance hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/sensitivity.py multirun/guidance
defaults:
  - override /policy: nomad_sim_v1
sweep_name: guidance
hydra:
  sweeper:
    params:
      method: odg_full
      env: noobs,randobs
      path: 1,2,3
      seed: 0
      guidance.weight: 0.01,0.05,0.2
      guidance.step_size: 0.25,1.0,4.0
