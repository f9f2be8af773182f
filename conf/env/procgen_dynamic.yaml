# Procedural offices (conf/env/procgen.yaml) with a person walking across the route, as
# conf/env/randobs_dynamic.yaml describes (beyond the paper; odg/sim/movers.py). The same
# `dynamic_obstacles` block works beside any env, e.g. on the val offices:
#   python run.py method=odg_full env=procgen_dynamic env.seed=7 path=3
#   python run.py method=odg_full env=procgen_val env.seed=3 +env.dynamic_obstacles.count=1
defaults:
  - procgen
  - _self_
name: procgen_dynamic_${.seed}
dynamic_obstacles:
  count: 1
  seed: 0
  reseed_per_episode: true
  shape: cylinder
  radius: 0.25
  height: 1.7
  speed_range: [0.3, 0.6]
  trigger_distance: 2.0
  lateral_distance: 1.5
  angle_jitter_deg: 30.0
  route_fraction: [0.35, 0.75]
