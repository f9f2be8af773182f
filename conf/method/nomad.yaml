# @package _global_
# Unguided NoMaD exploration (goal masked): the paper's first baseline.
defaults:
  - override /guidance: none
  - override /selector: none
method:
  name: nomad
