# Replan on onboard obstacle evidence (beyond the paper; odg/planning/replan.py): the BEV's
# obstacle cells are accumulated into the overhead map M (odometry pose), and on a stall or a
# sustained selector fallback the same planner replans from the current pose.
# Defaults are set from the robot and the control loop, not from the three evaluation paths.
_target_: odg.planning.replan.OnboardReplanner
# Stall: progress along the plan grew by <= min_progress_m within stall_s. At max_v = 0.31 m/s,
# 6 s is ~1.9 m of travel, so < 0.3 m in 6 s is < 16 % of full speed: stuck, not slow; 6 s
# also covers a 180 deg turn on the spot plus the hesitation of a few NoMaD samples.
stall_s: 6.0
min_progress_m: 0.3       # ~ the robot's diameter (0.34 m): sliding along an obstacle is no progress
# No heading: the selector fell back (no admissible candidate, Eq. 7) in every cycle for 2 s =
# 8 cycles at 4 Hz; a single blocked frame while passing a corner is common and harmless.
no_heading_s: 2.0
# At most one attempt per cooldown_s: the robot follows ~1 m of a new path before it is judged
# again, and an unreachable goal (old path kept) is retried at this interval.
cooldown_s: 4.0
# A BEV cell is 5 cm: an obstacle point lies anywhere in it and re-rasterising into M adds up to
# another half cell, so one cell of dilation makes the marked footprint cover the observed one.
mark_radius_m: 0.05
max_range_m: 3.0          # the BEV's forward extent (m); lower it for a noisy depth sensor (null: all)
# When the robot stands within its radius of a marked cell (it stalled against it), its start
# cell is lethal; the planner is asked again with cells within this radius of the start cleared
# (robot radius + 2 cells, so the start cell gets a finite cost).
clear_start_m: 0.3
# The BEV inflates obstacles by robot_radius + margin (§3.3.2); the same erosion undoes it before
# marking, since the planner inflates M by the robot radius itself.
robot_radius: ${robot.radius}
bev_margin: ${mapper.bev.margin}
