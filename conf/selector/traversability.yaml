# Two-tier traversability selector of Eq. 7 (§3.3.2); values from the paper.
_target_: odg.selection.traversability.TraversabilitySelector
num_headings: 37          # 5-degree fan
fan_deg: 90
horizon: 2.0              # L
near_range: 1.2           # L_n
rail_offset: 0.15         # s
unknown_weight_deg: 25    # lambda: rho = 1 is worth 25 degrees
