# The v4 candidate (not the default): 8,000 steps warm-started from v2 on v2's frames with the v4
# labels (a goal-masked sample's label drawn among its own route and the expert's routes toward 3
# sector goals from the same pose; goal frames up to 40 steps ahead; conf/train.yaml).
# Gates: docs/results/archive/policy_eval_v4/policy_eval.json (docs/policy.md, "v4").
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v4
checkpoint: ${odg_checkpoint:nomad_sim_v4.pth}  # not shipped: python runners/fetch_checkpoint.py nomad_sim_v4
