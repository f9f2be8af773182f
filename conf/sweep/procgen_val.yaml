# @package _global_
# Parameter choice (beyond the paper): the procedural benchmark on the `val` offices
# (env=procgen_val, disjoint from the `eval` offices of +sweep=procgen). 20 offices x 3 path kinds.
#   python run.py -m +sweep=procgen_val hydra/launcher=joblib hydra.sweeper.params.method=odg_full
sweep_name: procgen_val
hydra:
  sweeper:
    params:
      method: odg_noca,odg_full
      env: procgen_val
      env.seed: range(0,20)
      path: 1,2,3
      seed: 0
