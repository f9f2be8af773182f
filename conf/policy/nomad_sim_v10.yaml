# The v10 checkpoint, the default policy=nomad_sim since the swap: v8's weights, then 2,500 steps
# of the v5 recipe with the goal encoder trained and the goal-pose loss of runners/pretrain_goal.py
# kept on beside the official loss
# (goal_pose_weight 0.5, own-route goals 0-60 steps ahead; conf/train.yaml's v10 line).
# runners/eval_policy.py: every gate holds at 2 threads (goal passes 7/10) and at 1 thread (8/10),
# the first candidate to do so; on 30 fresh trials it passes as many as v8 (18/30 each):
# docs/results/policy_eval_v10/ (docs/policy.md).
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v10
checkpoint: ${odg_asset:nomad_sim_v10.pth}
