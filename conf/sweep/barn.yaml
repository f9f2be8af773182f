# @package _global_
# The BARN benchmark (issue 30): the reported set of 50 worlds spread uniformly over 0-249
# (0, 5, ..., 245; BARN numbers its worlds by difficulty, so the set spans it) x the six methods x
# both variants (barn: the cylinders on the overhead map; barn_unmapped: they appear after mapping,
# static) x both robots (the TurtleBot 4 and the Jackal-sized disc, conf/robot/jackal.yaml) x 2
# seeds, under the benchmark's rules (conf/episode/barn.yaml; records carry barn_score).
# 6 x 2 x 50 x 2 x 2 = 2,400 episodes, each up to 100 s simulated (400 control steps): on 2 cores
# with 2 joblib workers roughly a day. Choose any parameter on +sweep=barn_val (disjoint worlds).
# Worlds 250-299 are the benchmark's unseen ones: run them from their .world files (env.world_file).
#   python run.py -m +sweep=barn hydra/launcher=joblib hydra.launcher.n_jobs=2      (resumable)
#   python runners/tables.py multirun/barn --ci          # CIs clustered by world (barn_<K> = a layout)
# Each world is its own env name (barn_<K>, barn_unmapped_<K>): records pair across methods by
# world, and the CI tables pool each variant's worlds into its family (odg/analysis/stats.py).
# The order of the params is the order the episodes run (the first varies slowest): a variant x
# robot block (600 episodes, all methods and worlds) finishes before the next begins, seed 0 of a
# block before its seed 1, so a sweep stopped part way leaves whole tables; the rerun resumes.
sweep_name: barn
hydra:
  sweeper:
    # Hydra's basic sweeper composes (validates) every job of a batch before the first runs:
    # ~0.4 s each, 16 min for all 2,400 here; batches of 100 start within a minute, at a tail
    # of at most one episode per batch while the other worker waits
    max_batch_size: 100
    params:
      env: barn,barn_unmapped
      robot: turtlebot4,jackal
      seed: 0,1
      env.world: range(0,250,5)
      method: nomad,navidiffusor,odg_noca,odg_full,odg_plus_geo,mppi
      episode: barn
