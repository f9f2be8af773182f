# @package _global_
# ODG-NoMaD plus (beyond the paper): odg_full (direction cost toward d̂_trav, d̂_trav also to the
# controller) with an obstacle memory for the BEV (past frames registered by odometry,
# conf/memory/rolling.yaml), Eq. 7's hard rule graded to shorter near ranges before its fallback
# (conf/selector/graded.yaml) with hysteresis between the two sides of an obstacle, turning on the
# spot toward a heading far off the current one, and odg_replan's replanner on a stall or a
# sustained fallback (conf/replanner/onboard.yaml), which marks the remembered obstacles into the map.
defaults:
  - override /guidance: direction
  - override /selector: graded
  - override /execution: selected_turn
  - override /memory: rolling
  - override /replanner: onboard
method:
  name: odg_plus
