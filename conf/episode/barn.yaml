# The BARN benchmark's rules (its run script), beside the paper's (conf/episode/default.yaml):
# success within 1 m of the goal, a collision (any contact onset with anything but the floor) ends
# the run, 100 s limit. The loop stops when the robot is within 1 m of the goal (by odometry; exact
# without odometry noise). Records on a BARN course carry barn_score (odg/eval/metrics.py): success
# without collision x t_opt / clip(t, 2 t_opt, 8 t_opt), t_opt = l / max_v of the robot that ran (the
# benchmark's own 2 m/s is its Jackal's top speed), t from when the robot first is 0.1 m from the
# start, as the benchmark's clock.
defaults:
  - default
  - _self_
success_radius: 1.0
stop_radius: 1.0
time_budget_s: 100.0
end_on_collision: true
