# @package _global_
# ODG-NoMaD (full): direction cost (Eq. 6) toward the traversability-selected heading (Eq. 7),
# and d̂_trav supplied to the low-level controller too (§3.3.2, last sentence; conf/execution).
# `execution=sample0` gives the earlier reading (controller tracks sample 0 whatever d̂_trav).
defaults:
  - override /guidance: direction
  - override /selector: traversability
  - override /execution: selected
method:
  name: odg_full
