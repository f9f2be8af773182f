# @package _global_
# odg_safe with people seen as people (beyond the paper; docs/safety.md): the obstacle memory
# finds moving obstacles in successive BEV frames registered by odometry, tracks them and writes
# where each will be over the next horizon_s (constant velocity) into the BEV, so the selector and
# the replanner avoid it; the execution waits while no heading is admissible and a tracked mover
# is within yield_m (odg/mapping/mover_tracking.py, odg/control/execution.py). Only the onboard
# depth reaches the tracker: no ground-truth mover position. Parameters chosen on the people val
# offices (+sweep=procgen_val_people); odg_safe keeps its own row.
defaults:
  - odg_safe
  - _self_
method:
  name: odg_people
mapper:
  bev:
    tall_m: 1.0   # obstacle points this high mark a cell tall: a standing person (post-map boxes and bins are <= 0.8 m)
memory:
  hidden: true
  movers:
    floor_window_s: 1.0
    link_m: 0.15
    min_points: 3
    gate_m: 0.6
    window_s: 1.0
    max_age_s: 1.0
    min_hits: 3
    min_speed: 0.1
    horizon_s: 2.0
    horizon_step_s: 0.25
    min_radius: 0.15
    max_radius: 0.4
execution:
  yield_m: 1.0
  # slow to caution_v while >= caution_min_cells remembered obstacle cells off the overhead map,
  # unobserved this frame, lie within caution_m and caution_deg of the heading (a person seen
  # standing who may walk on out of the 70 deg view); needs memory.hidden
  caution_v: 0.1
  caution_m: 2.0
  caution_deg: 110.0
  caution_min_cells: 3
  look_around: false   # one turn on the spot before driving off
