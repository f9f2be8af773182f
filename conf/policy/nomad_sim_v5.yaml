# The v5 candidate (not the default): 6,000 steps from v4's weights on the v5 data (5 alternatives
# per step over +-135 deg, each with its goal view, which half the goal-conditioned samples take as
# their goal; conf/train.yaml). Holds 3 of 4 gates (contact 0.124, spread 0.414 m, 15.2 m/min);
# goal passes 5/10 against >= 7: docs/results/archive/policy_eval_v5/policy_eval.json (docs/policy.md, "v5").
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v5
checkpoint: ${odg_checkpoint:nomad_sim_v5.pth}  # not shipped: python runners/fetch_checkpoint.py nomad_sim_v5
