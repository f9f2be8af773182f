# Env-RandObs (§4.1): the same office and paths as noobs, plus light movable obstacles placed
# by a seeded generator on the planned routes AFTER the overhead map is built (unknown to map
# and planner). The placement is fixed by `random.seed`, not by the episode seed.
defaults:
  - noobs
  - _self_
name: randobs
post_map_obstacles:
  fixed: []
  reseed_per_episode: false   # true: re-drawn per episode from (random.seed, episode seed)
  random: {count: 3, seed: 0, near_path: true, min_clearance_to_start_goal: 0.8,
           size_range: [0.35, 0.5], height_range: [0.4, 0.8], lateral_offset: 0.08}
