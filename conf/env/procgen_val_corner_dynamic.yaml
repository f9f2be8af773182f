# The corner val offices (conf/env/procgen_val_corner.yaml: every post-map obstacle at a corner of
# its route) with a person walking across the route (conf/env/procgen_dynamic.yaml): the hard
# cases of both kinds at once, where a person's trail can close the near side of a detour. For
# choosing odg_people's parameters; the reported people envs stay unseen.
#   python run.py -m +sweep=procgen_val_corner_people_dynamic hydra/launcher=joblib
defaults:
  - procgen_dynamic
  - _self_
name: procgen_val_corner_dynamic_${.seed}
generator:
  split: val
  post_map_count: [3, 3]
  post_map_placement: corner
