# Episode rules, the same for every method (see odg/eval/episode.py: EpisodeSettings).
rate_hz: 4.0
stop_radius: 0.2
success_radius: 0.5
time_budget_s: null       # null: budget_factor * shortest path / max_v + budget_offset_s
budget_factor: 2.0
budget_offset_s: 10.0
waypoint_index: 2         # NoMaD deployment: waypoint 2 of the executed sample (conf/execution)
physics_hz: 60.0
odometry_noise: {trans_frac_std: 0.0, rot_frac_std: 0.0, yaw_drift_std: 0.0}
