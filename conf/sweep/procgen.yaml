# @package _global_
# Procedural benchmark (beyond the paper): 6 methods (the paper's four, odg_plus, odg_plus_geo)
# x 30 generated offices (env.seed=0..29, the `eval` seed range, never a training room)
# x 3 path kinds (1 direct, 2 one turn, 3 multi-segment) x episode seed 0 = 540 episodes
# (~10-20 s each on 2 cores: about 1.5 h with 2 joblib workers). Every layout is its own env name
# (procgen_<K>), so records pair across methods by layout. This is docs/results/procgen/.
#   python run.py -m +sweep=procgen hydra/launcher=joblib hydra.launcher.n_jobs=2   (resumable)
#   python runners/tables.py multirun/procgen --reference odg_plus_geo   # CI + paired tables (n = 30 per cell)
sweep_name: procgen
hydra:
  sweeper:
    params:
      method: nomad,navidiffusor,odg_noca,odg_full,odg_plus,odg_plus_geo
      env: procgen
      env.seed: range(0,30)
      path: 1,2,3
      seed: 0
