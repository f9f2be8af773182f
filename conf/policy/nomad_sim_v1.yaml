# The first sim checkpoint (4,000 steps on 64 rooms of pure-pursuit data, odg/policy/datagen.py).
# It is today's nomad_sim (the v2 candidate did not pass runners/eval_policy.py's gates); this
# name stays pinned to it so that tables made with it replay after a future swap.
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v1
checkpoint: ${odg_asset:nomad_sim.pth}
