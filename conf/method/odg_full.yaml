# @package _global_
# ODG-NoMaD (full): direction cost (Eq. 6) toward the traversability-selected heading (Eq. 7).
defaults:
  - override /guidance: direction
  - override /selector: traversability
method:
  name: odg_full
