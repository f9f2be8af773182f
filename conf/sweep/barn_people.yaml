# @package _global_
# odg_people on BARN's reported 50 worlds (0, 5, ..., 245) under the benchmark's rules (issue 31's
# BARN rows): both robots (the TurtleBot 4 and the Jackal's box), both variants, seed 0, as shipped
# (its parameters were chosen on the procgen val offices; none is tuned on BARN):
# 2 x 2 x 50 = 200 episodes. The other methods' rows are the archived +sweep=barn and
# +sweep=barn_jackal_box runs of the same worlds and seed (docs/results/barn/).
#   python run.py -m +sweep=barn_people hydra/launcher=joblib hydra.launcher.n_jobs=2   (resumable)
sweep_name: barn_people
hydra:
  sweeper:
    max_batch_size: 100
    params:
      robot: turtlebot4,jackal_box
      seed: 0
      env: barn,barn_unmapped
      env.world: range(0,250,5)
      method: odg_people
      episode: barn
