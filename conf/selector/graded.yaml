# Eq. 7 with a graded hard rule (beyond the paper; odg/selection/graded.py): the paper's values,
# and when no heading is admissible within L_n = 1.2 m the rule is retried at shorter near
# ranges (0.9, 0.6, 0.4 m: the distance of 3, 2 and ~1.3 control cycles at max_v) before the
# longest-free-ray fallback.
_target_: odg.selection.graded.GradedTraversabilitySelector
num_headings: 37
fan_deg: 90
horizon: 2.0
near_range: 1.2
rail_offset: 0.15
unknown_weight_deg: 25
shorter_ranges: [0.9, 0.6, 0.4]
# Hysteresis: after deviating to one side of d̂, the other side costs 45 deg more until d̂ itself
# is clear again. 45 deg > the 27 deg the robot turns in one cycle at max_w = 1.9 rad/s, so one
# cycle's rotation (which moves the turned-away side out of view) cannot flip the choice alone.
side_switch_deg: 45
