# @package _global_
# Choosing odg_safe's static layer (docs/safety.md) on the corner val offices, at the margin chosen
# before (0.025): odg_safe as shipped, i.e. memory.static_map=false, beside the static_map=true
# runs of +sweep=procgen_val_corner_margin; 20 episodes (docs/results/procgen_val_corner/safe_nostatic/).
#   python run.py -m +sweep=procgen_val_corner_nostatic hydra/launcher=joblib
sweep_name: procgen_val_corner_nostatic
hydra:
  sweeper:
    params:
      method: odg_safe
      env: procgen_val_corner
      env.seed: range(0,10)
      path: 2,3
      seed: 0
