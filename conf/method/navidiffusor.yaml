# @package _global_
# NaviDiffusor-style point-goal cost guidance on the active path point, then B (§4.1.3).
defaults:
  - override /guidance: goal
  - override /selector: none
method:
  name: navidiffusor
