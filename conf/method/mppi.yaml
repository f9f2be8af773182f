# @package _global_
# Classical baseline (beyond the paper): an MPPI local planner (conf/local_planner/mppi.yaml) follows
# the same active waypoint of the same RDP path and commands (v, w) itself at the same 4 Hz; no
# diffusion policy, guidance or selector. Its costmap is the onboard BEV with the obstacle memory
# (conf/memory/rolling.yaml), as Nav2's rolling local costmap keeps what it has seen: on the
# per-frame BEV (memory=none) the 70 deg view turns a sampling planner toward whichever side it
# cannot see, and it dithers there (procgen_val 0-4 x 3 paths: SR 0.87 / CR 0.53 per-frame
# against 1.00 / 0.00 with the memory).
defaults:
  - override /guidance: none
  - override /selector: none
  - override /memory: rolling
  - override /local_planner: mppi
method:
  name: mppi
