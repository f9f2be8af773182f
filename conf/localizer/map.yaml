# The odometry pose matched against the overhead map M every `period` cycles (beyond the paper;
# odg/mapping/map_localization.py, docs/sensors.md): the onboard frame's points above z_high
# (walls and tall furniture) scored on the distance to M's edges over a grid of poses around the
# odometry's; the best kept when it matches clearly better. Any method can use it:
#   python run.py method=odg_plus_geo env=randobs sensors=actuation sensors.scale=2 localizer=map
_target_: odg.mapping.map_localization.MapLocalizer
period: 4            # control cycles between matches (1 Hz at 4 Hz)
window_m: 0.25       # search +-0.25 m ...
step_m: 0.05         # ... at 5 cm (M's cells), then +-5 cm at 1.25 cm (refine)
window_deg: 4.0      # and +-4 deg at 1 deg, then +-1 deg at 0.25 deg
step_deg: 1.0
refine: true
sigma_m: 0.05        # the field's width: one cell of M
z_high: 0.85         # scan points above the tabletops (0.75 m) and post-map boxes (<= 0.8 m) ...
z_max: ${mapper.bev.z_max}   # ... and below the BEV's ceiling
max_range_m: 4.0     # stereo depth error grows as z^2 (2 % at 4 m on the OAK-D)
max_points: 300
min_points: 30       # fewer points near M's edges in view: no match this cycle
min_score: 0.5       # the best pose's mean field value (1: every point on an edge of M)
min_gain: 0.02       # and it must beat the odometry pose by this much
gain: 1.0            # the share of the correction applied
prior: 0.02          # the score lost by a correction at the window's edge: ties go to no correction
max_dist_m: 0.3      # scan points farther from M's edges at the odometry pose are left out (null: none; val: docs/sensors.md)
ambiguity: 0.03      # candidates scoring within this of the best fit as well; along a direction
max_spread_m: 0.05   # they spread wider than this (std; a single wall), no correction is made,
max_spread_deg: 1.0  # nor in yaw past this
confirm_m: null      # m: apply a correction only when the previous match proposed one this near (null: always)
