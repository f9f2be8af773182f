# @package _global_
# odg_plus with the geodesic selector (beyond the paper; conf/selector/geodesic.yaml): the same
# memory, execution (d̂_trav to the controller, turning on the spot) and replanner as odg_plus, but
# d̂_trav is the admissible heading (±180°) nearest to the waypoint by the obstacle-aware distance
# over the remembered BEV instead of the one nearest to d̂. odg_plus keeps its own row.
defaults:
  - override /guidance: direction
  - override /selector: geodesic
  - override /execution: selected_turn
  - override /memory: rolling
  - override /replanner: onboard
method:
  name: odg_plus_geo
# The BEV window centred on the robot (forward, half width, back; the paper's is 3, 3, 0.5): the
# remembered obstacles behind it stay in the geodesic field when it turns on the spot.
mapper:
  bev:
    extent: [3.0, 3.0, 3.0]
