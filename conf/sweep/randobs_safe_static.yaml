# @package _global_
# odg_safe with the static layer (memory.static_map=true, its setting before the val choice that
# turned it off) on the reported randobs scenes: docs/results/randobs_safe/static_layer/.
#   python run.py -m +sweep=randobs_safe_static hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: randobs_safe_static
hydra:
  sweeper:
    params:
      method: odg_safe
      memory.static_map: 'true'
      env: randobs,randobs_fixed
      path: 1,2,3
      seed: range(0,10)
