# The v6 candidate (not the default): 4,000 steps from v5's weights, goal_alternatives 0.7 (v5: 0.5),
# on the v5 data. Fails 2 of 4 gates at 2 threads (contact 0.159, goal passes 6/10; goal masked 7/10)
# and 1 at 1 thread (6/10): docs/results/archive/policy_eval_v6/ (docs/policy.md, "v6").
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v6
checkpoint: ${odg_checkpoint:nomad_sim_v6.pth}  # not shipped: python runners/fetch_checkpoint.py nomad_sim_v6
