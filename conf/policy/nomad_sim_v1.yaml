# The first sim checkpoint (4,000 steps on 64 rooms of pure-pursuit data, odg/policy/datagen.py),
# kept so that tables made with it can be replayed: python run.py ... policy=nomad_sim_v1
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v1
checkpoint: ${odg_asset:nomad_sim_v1.pth}
