# As `selected` (d̂_trav to the controller), and a waypoint more than turn_in_place_deg off the
# robot's heading is turned towards on the spot (v = 0) instead of driving a wide arc into
# unseen space. 45 deg: at max_w = 1.9 rad/s, the turn takes ~0.4 s, under two control cycles.
_target_: odg.control.execution.Execution
sample: aligned
heading: selected
turn_in_place_deg: 45.0
