# @package _global_
# ODG-NoMaD (full) + replanning (beyond the paper): odg_full's direction cost (Eq. 6) toward the
# traversability-selected heading (Eq. 7), and the global path replanned on onboard obstacle
# evidence when progress stalls or no heading is admissible (conf/replanner/onboard.yaml).
defaults:
  - override /guidance: direction
  - override /selector: traversability
  - override /replanner: onboard
  - override /execution: selected
method:
  name: odg_replan
