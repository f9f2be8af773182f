# The v2 candidate (not the default): 3,500 steps, fast recipe, on 128 rooms of DART expert data
# (odg/policy/expert_data.py, conf/train.yaml). It failed the quality gates and did not beat v1
# on each (docs/results/archive/policy_eval_v2/policy_eval.json), so nomad_sim stays v1.
defaults:
  - nomad_sim
  - _self_
name: nomad_sim_v2
checkpoint: ${odg_checkpoint:nomad_sim_v2.pth}  # not shipped: python runners/fetch_checkpoint.py nomad_sim_v2
