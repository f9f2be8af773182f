# @package _global_
# Guidance sensitivity: w x eta of the direction cost for odg_full (and odg_noca), all paths.
#   python run.py -m +sweep=guidance hydra/launcher=joblib
#   python runners/sensitivity.py multirun/guidance
sweep_name: guidance
hydra:
  sweeper:
    params:
      method: odg_full
      env: noobs,randobs
      path: 1,2,3
      seed: 0,1
      guidance.weight: 0.01,0.05,0.2
      guidance.step_size: 0.25,1.0,4.0
