# @package _global_
# odg_safe with people seen as people (beyond the paper; docs/safety.md): the obstacle memory
# finds moving obstacles in successive BEV frames registered by odometry, tracks them and writes
# where each will be over the next horizon_s (constant velocity) into the BEV, so the selector and
# the replanner avoid it; the execution waits while no heading is admissible and a tracked mover
# is within yield_m, slows beside a tall obstacle off the map that has left the view (a person
# seen standing), and turns once on the spot before driving off (odg/mapping/mover_tracking.py,
# odg/mapping/obstacle_memory.py, odg/control/execution.py). Only the onboard depth reaches the
# method: no ground-truth mover position. Chosen on the people val offices (10 val offices x 3
# paths with a person crossing, 24 episodes; and the same 30 routes without one), rule: the
# lowest MCR with SR >= 0.90 there and SR >= 0.95, CR <= 0.05 without a person:
#   tracker + yield only (+sweep=procgen_val_people)          MCR 0.75  SR 1.00  (odg_safe 0.83)
#   + caution 0.1, tall 1.0 (grid-only tall; _caution sweep) MCR 0.58  SR 1.00  static 1.00/0.00
#   + caution 0.2, tall 1.0                                   MCR 0.58  SR 1.00  (tie: 0.1 kept, see docs)
#   + caution 0.1, every hidden obstacle (no tall rule)        MCR 0.21  SR 0.58  static SR 0.87
#   (+sweep=procgen_val_people_look, tall at any range:)
#   look_around false, tall 1.0 / 0.9                          MCR 0.54 / 0.62  SR 1.00 / 1.00
#   look_around true,  tall 1.0                                MCR 0.21  SR 0.96  static 1.00/0.00
#   look_around true,  tall 0.9                                MCR 0.17  SR 0.92  static 1.00/0.03  <- kept
# Then two mechanisms behind odg_people's randobs time-outs (docs/safety.md: in all 12 static
# failures the replanned route led back into the passage the BEV refused, a second stall within
# 0.5 m of the first; in 11 the tracker saw movers with no person in the scene, from the edge
# cells of post-map boxes that flicker between floor and obstacle), chosen on val:
#   memory.movers.quiet_s (+sweep=procgen_val_people_quiet; corner val offices,
#   +sweep=procgen_val_corner_people with look_around=true): 1.0 and 2.0 s tie everywhere
#   (people MCR 0.12, SR 1.00; static 1.00/0.00; phantom-mover steps 1.1 % -> 0 %): 1.0 kept
#   replanner.repeat_block_m 0.5 on the corner val offices (20): SR 0.85 -> 0.95, CR 0.05 both;
#   on the people val offices with 3 crossings per route (+sweep=procgen_val_people_seeds, 72):
#   people SR 1.00, MCR 0.10                                                            <- shipped
#   + memory.tall_renew (a tall mark renewed while seen standing from close): MCR 0.11 (not kept)
#   + execution.caution_m 3.0 (caution from farther): MCR 0.22, SR 0.99 (not kept)
# On the corner val offices with a person (env=procgen_val_corner_dynamic, 54; shipped: SR 0.80,
# MCR 0.24), the same rule; off in odg/planning/replan.py, and not kept:
#   replanner.skip_dynamic: the shipped outcomes (+sweep=procgen_val_corner_people_dynamic)
#   replanner.skip_tall: the shipped outcomes (+sweep=procgen_val_corner_people_tall)
#   replanner.skip_structure: SR 0.91, MCR 0.24, but the corner offices without a person
#     SR 0.95 -> 0.90 (+sweep=procgen_val_corner_structure)
# Under sensors=realistic (docs/sensors.md), not in this method:
#   selector.narrow_gain_m 0.3 (+sweep=narrow_val): SR 117 -> 119 of 120, CR 7 -> 9: not kept
#   memory.hidden_max_m 1.0 + memory.structure_m 0.3 (+sweep=hidden_val_structure): the caution's
#     steps with no person 409 -> 1, SR 58 -> 57, people val SR 72 -> 71, contacts 7 -> 8: kept as
#     a setting for a drifting drive (append both); on the eval sweeps it changes no goal
# On the people val routes (ideal), not in this method:
#   mapper.bev.clip_rows 1 (an obstacle the view cuts off, never seen low, is a possible person;
#     +sweep=clip_val): SR 1.00 -> 0.83, contacts 7 -> 7; val offices CR 0.00 -> 0.07: not kept
# On the people val routes (72) and the corner val offices with a person (54), the same rule
# (+sweep=tracker_val; docs/results/tracker_val/):
#   memory.movers.max_age_s 3.0 (a track held 3 s after its last sighting, not 1 s): runs touching
#     the person 20 -> 18, SR 115 -> 116; without a person every trajectory the same         <- kept
#   memory.movers.min_hits 2: every trajectory the same (a velocity needs 3 centroids)
# The runs before it (max_age_s 1.0) are method=odg_people memory.movers.max_age_s=1.0.
# odg_safe keeps its own row; the first odg_people (before quiet_s and repeat_block_m) is
# docs/results/people_randobs/first/ and people_procgen/first/.
defaults:
  - odg_safe
  - _self_
method:
  name: odg_people
mapper:
  bev:
    tall_m: 0.9   # obstacle points this high mark a cell tall: a standing person (post-map boxes and bins are <= 0.8 m);
                 # the onboard camera (0.25 m up, pitched 10 deg down) sees 0.9 m up beyond ~2.0 m
memory:
  hidden: true
  movers:
    floor_window_s: 1.0
    link_m: 0.15
    min_points: 3
    gate_m: 0.6
    window_s: 1.0
    max_age_s: 3.0   # a track lives this long after its last sighting, predicted at constant velocity (chosen on val)
    min_hits: 3
    min_speed: 0.1
    horizon_s: 2.0
    horizon_step_s: 0.25
    min_radius: 0.15
    max_radius: 0.4
    quiet_s: 1.0   # a dynamic cell held no obstacle this long before: no flickering box edge
replanner:
  repeat_block_m: 0.5   # a stall within 0.5 m of an earlier stall's start closes that passage (odg/planning/replan.py)
  block_len_m: 1.0
execution:
  yield_m: 1.0
  # slow to caution_v while >= caution_min_cells remembered obstacle cells off the overhead map,
  # unobserved this frame, lie within caution_m and caution_deg of the heading (a person seen
  # standing who may walk on out of the 70 deg view); needs memory.hidden
  caution_v: 0.1
  caution_m: 2.0
  caution_deg: 110.0
  caution_min_cells: 3
  look_around: true   # one turn on the spot before driving off (3.5 s)
