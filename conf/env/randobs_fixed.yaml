# Env-RandObs with immovable post-map obstacles (beyond the paper): the same office, paths and
# obstacle placement as randobs, but the obstacles cannot be pushed aside (mass 0 = static in
# PyBullet: a parked cart, a closed door leaf). This is where replanning (method=odg_replan) has
# something to do: a robot that bumps into one stalls instead of shoving it off its path.
defaults:
  - randobs
  - _self_
name: randobs_fixed
post_map_obstacles:
  mass: 0.0
