# @package _global_
# ODG-NoMaD (full) as this framework first read §3.3.2: d̂_trav (Eq. 7) steers the direction
# cost (Eq. 6) only, and the PD controller tracks sample 0's waypoint whatever the selector chose.
# Kept so earlier tables can be replayed and compared with odg_full, which also hands d̂_trav to
# the controller (conf/execution/selected.yaml).
defaults:
  - override /guidance: direction
  - override /selector: traversability
  - override /execution: sample0
method:
  name: odg_full_guidance_only
