# @package _global_
# odg_plus_geo with the replanner writing onboard obstacles into M at the size they were seen
# (beyond the paper; docs/safety.md): odg_plus_geo's memory, geodesic selector, turning execution
# and replanner, but the replanner marks only each frame's own obstacle points at their cells and
# clears marks where the floor is seen again (replanner.marks=seen), instead of the closing of
# the remembered, inflated BEV (marks=closing), which grows a box by 0.15-0.25 m on each side the
# robot sees and closes the near-side gap at a path corner; and a BEV margin chosen on val.
# memory.static_map (the overhead map's obstacles in every BEV) is an option, off (chosen on
# val). odg_plus_geo keeps its own row.
defaults:
  - override /guidance: direction
  - override /selector: geodesic
  - override /execution: selected_turn
  - override /memory: rolling
  - override /replanner: onboard
method:
  name: odg_safe
mapper:
  bev:
    extent: [3.0, 3.0, 3.0]
    # chosen on the corner val offices (+sweep=procgen_val_corner, procgen_val_corner_margin; 20
    # episodes each; rule: the highest SR with CR <= 0.05, ties to the larger margin):
    #   margin 0.05 (odg_plus_geo's): SR 0.85  CR 0.20  SPL 0.741
    #   margin 0.025              : SR 0.90  CR 0.05  SPL 0.780   <- shipped
    #   margin 0.0                : the same 20 episodes (0.17 + 0.025 m rasterises, at 5 cm cells,
    #                               to the 0.17 m disc: 57 cells; 0.22 m is 89)
    margin: 0.025
memory:
  # M's OCCUPIED cells as BEV obstacles (Nav2's static layer): it cures randobs path 2's deadlock
  # under the tabletop but narrows passages beside furniture. Chosen on the corner val offices
  # (20 episodes, margin 0.025; rule: the highest SR with CR <= 0.05):
  #   static_map true : SR 0.90  CR 0.05  SPL 0.780
  #   static_map false: SR 0.95  CR 0.05  SPL 0.819   <- shipped
  static_map: false
replanner:
  marks: seen
  mark_radius_m: 0.0   # each point at its cell; the planner's inflation by the robot radius closes 1-cell holes
