# @package _global_
# BARN parameter choice: 25 worlds disjoint from the reported set of +sweep=barn (2, 12, ..., 242:
# none is a multiple of 5), spread over 0-249 as it is, under the benchmark's rules; the same
# variants and robots. Choose anything here, never on the reported worlds.
#   python run.py -m +sweep=barn_val hydra/launcher=joblib hydra.sweeper.params.method=odg_plus_geo
sweep_name: barn_val
hydra:
  sweeper:
    params:
      method: odg_full,odg_plus_geo,mppi
      env: barn,barn_unmapped
      env.world: range(2,250,10)
      robot: turtlebot4,jackal
      episode: barn
      seed: 0
