# @package _global_
# odg_people replanning as soon as its route ahead is blocked (beyond the paper; docs/safety.md):
# the replanner's third trigger (odg/planning/replan.py, replanner.blocked_ahead_m): the route from
# clear_start_m to clear_start_m + blocked_ahead_m past the robot's progress passes within the
# robot radius of a cell the onboard camera marked (the planner's own lethal test; Nav2's
# IsPathValid). odg_people replans only on a stall (6 s without 0.3 m of progress) or a sustained
# fallback, and every randobs goal it misses is such a stall replan at 15.5-17 s that leaves the
# detour round the obstacle no slack (docs/safety.md). Everything else is odg_people's.
# Chosen on val (+sweep=blocked_val: the 72 people val routes A, the 54 corner val routes with a
# person B, the 30 val routes C and the 20 corner val routes D, no person in C-D; rule in the sweep
# file, fixed before the run; docs/results/blocked_val/):
#   odg_people (no trigger)  A+B SR 116 of 126, 18 touching the person; C 1.00/0.00, D 0.95/0.05
#   blocked_ahead_m 1.0      A+B SR 119, 22 touching: fails (i)
#   blocked_ahead_m 2.0      A+B SR 122, 18 touching; C 1.00/0.00, D 0.95/0.00  <- kept (A-D SR 171 of 176)
#   blocked_ahead_m 3.0      A+B SR 119, 17 touching; C 1.00/0.00 (A-D at most 169)
# With sensors that err, append localizer=map (checked for this method on val, +sweep=localizer_ahead_val:
# no SR or CR lost under sensors=realistic or the drive at 2x); under sensors=realistic it keeps SR 0.90,
# CR 0.03 on randobs and 0.99 / 0.03 on the 30 eval offices (docs/sensors.md).
# Tried on val, not kept (+sweep=caution_val; docs/results/caution_val/): mapper.bev.tall_m null, the caution
# for every hidden off-map obstacle, not only those seen tall: on the 72 people val routes SR 0.99 -> 0.71 at
# caution_v 0.1 (runs touching the person 10 -> 9) and 25 touching at 0.2 (the crossing is timed to the capped speed).
defaults:
  - odg_people
  - _self_
method:
  name: odg_people_ahead
replanner:
  blocked_ahead_m: 2.0
