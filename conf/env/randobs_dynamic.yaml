# Env-RandObs with people walking across the route (beyond the paper; odg/sim/movers.py): the
# same office, paths and post-map obstacles as randobs, plus a person-sized kinematic obstacle
# (cylinder r 0.25 m, 1.7 m tall) added after mapping, unknown to map and planner. It stands
# 1.5 m beside the episode's planned route until the robot is within trigger_distance of its
# crossing point, then walks across (perpendicular +- 30 deg, 0.3-0.6 m/s) timed to meet the
# robot there if the robot kept its speed, and stops 1.5 m on the other side. It does not yield:
# the robot cannot push it. Crossings are drawn from (seed, path, episode seed).
#   python run.py method=odg_full env=randobs_dynamic path=2 seed=1
#   python run.py -m +sweep=dynamic hydra/launcher=joblib hydra.launcher.n_jobs=2
defaults:
  - randobs
  - _self_
name: randobs_dynamic
dynamic_obstacles:
  count: 1                    # movers per episode (1-2 fit the paper's routes)
  seed: 0
  reseed_per_episode: true    # false: every seed of a path meets the same crossing
  shape: cylinder             # cylinder | box (2 radius square footprint)
  radius: 0.25
  height: 1.7
  speed_range: [0.3, 0.6]     # m/s, drawn per mover
  trigger_distance: 2.0       # m from the crossing point to the robot's true position
  lateral_distance: 1.5       # m either side of the route (shortened by walls, >= 0.8 m)
  angle_jitter_deg: 30.0      # walk direction: the route's normal +- this
  route_fraction: [0.35, 0.75]  # where on the planned route it crosses (arc-length fraction)
