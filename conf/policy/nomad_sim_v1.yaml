# The first sim checkpoint (4,000 steps on 64 rooms of pure-pursuit data, odg/policy/datagen.py).
# It was nomad_sim until the v10 swap; this name stays pinned to it so that the tables made with it
# (docs/results/archive/v1/ and every other archive older than the swap) replay: append policy=nomad_sim_v1.
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v1
checkpoint: ${odg_asset:nomad_sim_v1.pth}
