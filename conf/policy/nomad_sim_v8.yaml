# The v8 candidate (not the default): v5's weights, its goal encoder pretrained on goal poses
# (runners/pretrain_goal.py), then 2 x 2,500 steps of the v5 recipe with that encoder frozen (v7,
# then v8; conf/train.yaml). The first checkpoint that reads its goal image (runners/probe_goal.py:
# 0.370 against chance 0.253). runners/eval_policy.py: every gate holds at 2 threads (goal passes
# 7/10), the goal gate fails at 1 thread (5/10): docs/results/archive/policy_eval_v8/
# (docs/policy.md, "v7 and v8").
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v8
checkpoint: ${odg_checkpoint:nomad_sim_v8.pth}  # not shipped: python runners/fetch_checkpoint.py nomad_sim_v8
