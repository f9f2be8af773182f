# Procedural benchmark offices (beyond the paper): env.seed=K picks one generated office of the
# `eval` seed range (disjoint from the policy's training rooms) with the paper's three kinds of
# start-goal pair, classified by the RDP segment count of the path an episode plans on the
# overhead map (epsilon of conf/segmenter/rdp.yaml): path=1 direct (1 segment), path=2 one turn
# (2 segments), path=3 multi-segment (>= 3). 1-3 post-map obstacles on the planned routes
# (count drawn per seed; placed as in randobs); every pair stays reachable on the true scene.
# See odg/sim/procgen_paths.py.
#   python run.py method=odg_full env=procgen env.seed=7 path=3
#   python runners/plan.py env=procgen env.seed=3
name: procgen_${.seed}      # records and tables tell layouts apart by name
seed: 0                     # benchmark seed, an integer in [0, 1000000)
generator:
  _target_: odg.sim.procgen_paths.procgen_layout
  seed: ${..seed}
  post_map_count: [1, 3]    # [lo, hi] post-map obstacles, drawn per seed
# overhead camera: auto-placed above the room centre, high enough to see all of it
