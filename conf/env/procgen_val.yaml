# The procedural offices of the `val` seed range: disjoint from the `eval` offices the tables
# report and from the policy's training rooms. Parameters are chosen here, never on `eval`.
#   python run.py -m +sweep=procgen_val hydra/launcher=joblib
defaults:
  - procgen
  - _self_
name: procgen_val_${.seed}
generator:
  split: val
