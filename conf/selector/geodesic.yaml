# Eq. 7's fan and hard rule with a geodesic soft rule (beyond the paper; odg/selection/geodesic.py):
# of the admissible headings, the one whose probe point is nearest to the active waypoint by the
# obstacle-aware distance over the BEV (+ the obstacle memory), instead of the one nearest to d̂.
# Values: the field's (unknown_factor, obstacle_factor, inflation_factor, clearance_decay) are
# conf/local_planner/mppi.yaml's, chosen there on procgen_val; the rest are stated below and were
# checked on env=procgen_val only (README, "Collision avoidance"). rail_offset was chosen there
# (offices 0-19 x 3 paths, 60 episodes per value; rule: the highest SR with CR <= 0.05, the
# strictest CR target of the issue):
#   rail_offset 0.15 (Eq. 7's): SR 0.95  CR 0.000  SPL 0.849   (the rails close gaps the robot fits)
#   rail_offset 0.08          : SR 1.00  CR 0.050  SPL 0.927   <- shipped
#   rail_offset 0.00          : SR 1.00  CR 0.083  SPL 0.954
# narrow_gain_m (a heading with only its centre ray clear admitted where it saves this much; off,
# so it is not set here) was tried on the val and corner val offices and not kept: SR 117 -> 119
# of 120, CR 7 -> 9 (+sweep=narrow_val, narrow_val_turn; docs/sensors.md).
_target_: odg.selection.geodesic.GeodesicSelector
num_headings: 73          # 5-degree fan ...
fan_deg: 180              # ... all round: turning back out of a pocket is a candidate
horizon: 2.0              # L (Eq. 7's fallback: the longest obstacle-free ray up to L)
near_range: 0.6           # hard rule: no inflated obstacle on ray or rails within 0.6 m (~2 cycles at max_v)
rail_offset: 0.08         # s: rails at ±0.08 m (Eq. 7: 0.15), chosen on procgen_val (see below)
unknown_weight_deg: 25    # only used by the no-waypoint (Eq. 7) path
probe: 0.6                # m: each heading's distance-to-waypoint is read this far along it (= near_range)
w_phi_m_per_rad: 0.05     # m per rad of |phi|: between near-equal detours, the one closer to d-hat
switch_margin_m: 0.1      # last frame's heading is kept unless another is 0.1 m (2 cells) nearer
unknown_factor: 1.0       # crossing an unknown cell costs as a free one (the view is 70 deg wide)
obstacle_factor: 50.0     # crossing an inflated obstacle cell (finite: the field exists from inside one)
inflation_factor: 2.0     # x (1 + 2 exp(-10 d)) near obstacles: a detour keeps some distance
clearance_decay: 10.0     # 1/m
