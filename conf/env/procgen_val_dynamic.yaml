# The val offices (conf/env/procgen_val.yaml) with a person walking across the route, as
# conf/env/procgen_dynamic.yaml on the eval offices: where the mover tracking and yielding of
# odg_safe are chosen (docs/safety.md); the reported people envs stay unseen.
#   python run.py -m +sweep=procgen_val_dynamic hydra/launcher=joblib
defaults:
  - procgen_dynamic
  - _self_
name: procgen_val_dynamic_${.seed}
generator:
  split: val
