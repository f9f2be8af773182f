# The v5 candidate: v4's weights trained on the v5 data (5 alternatives per step over +-135 deg,
# each with its goal view, which half the goal-conditioned samples take as their goal; conf/train.yaml).
# Gates: docs/results/policy_eval_v5/policy_eval.json (README "A v5 candidate").
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v5
checkpoint: ${odg_asset:nomad_sim_v5.pth}
