# @package _global_
# ODG-NoMaD without collision avoidance: direction cost (Eq. 6) toward the path heading.
defaults:
  - override /guidance: direction
  - override /selector: none
method:
  name: odg_noca
