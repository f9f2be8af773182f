# Procedural offices of the `val` seed range with every post-map obstacle at a corner of its
# route (the hard case of a detour: which side, and how far round), for choosing parameters of the
# methods beyond the paper; the reported envs (randobs, procgen) stay unseen. Three obstacles, one
# per path; a straight path has no corner and gets its obstacle along the route as in procgen.
#   python run.py -m +sweep=procgen_val_corner hydra/launcher=joblib
defaults:
  - procgen_val
  - _self_
name: procgen_val_corner_${.seed}
generator:
  post_map_count: [3, 3]
  post_map_placement: corner
