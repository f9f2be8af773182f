# The val offices (conf/env/procgen_val.yaml) with a person walking across the route, as
# conf/env/procgen_dynamic.yaml on the eval offices: where the mover tracking and yielding of
# odg_safe are chosen (docs/safety.md); the reported people envs stay unseen.
# The mover tracker is off in every method as shipped (memory.movers: null); +memory.movers={}
# turns it on with its defaults (odg/mapping/mover_tracking.py), and runners/mover_contacts.py
# counts each contact with the person by its cause from the sweep dir:
#   python run.py -m method=odg_safe env=procgen_val_dynamic env.seed=0,1,2 path=1,2,3 +memory.movers={} hydra/launcher=joblib
defaults:
  - procgen_dynamic
  - _self_
name: procgen_val_dynamic_${.seed}
generator:
  split: val
