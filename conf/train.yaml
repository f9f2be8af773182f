# Training of the shipped sim checkpoint (python runners/train_policy.py [key=value ...]).
# Defaults follow NoMaD's train/config/nomad.yaml where it applies (goal_mask_prob 0.5,
# alpha 1e-4, AdamW, cosine schedule with warm-up, EMA power 0.75, 10 diffusion steps,
# context 3, horizon 8, 96x96 frames). Deviations, all forced by 2 CPU cores:
#   arch: EfficientNet width/depth 0.35 (same module tree; docs/architecture.md §5 measured ~1 s/step at batch 32)
#   steps/lr: NoMaD trains far longer at lr 1e-4; our short runs use lr 3e-4 (see docs/policy.md).
#   recipe: fast = plain swish + channels-last (same loss, benchmarks/bench_train.py); eager = v1's.
# v5 (this file): v4's recipe on v5 data (runners/make_dataset.py --alt-goals 5 --alt-fov 270
# --alt-goal-frames): 5 alternatives, one per 54-degree sector of +-135 degrees (v4: 3 of +-90: a label set
# whose own spread, 0.25 m, lay under the 0.30 m gate), and each alternative's goal view, which half
# the goal-conditioned samples take as goal with that alternative's label (goal_alternatives): one
# view, several goals, several futures, so the goal image must be read (v4 ignored it: goal-masked it
# passed 6/10 goal trials, goal-conditioned 4/10). Warm-started from v4's exported weights; exported
# as nomad_sim_v5 until it passes runners/eval_policy.py's gates. goal_alternatives 0.5, not 1: the
# other half keep their own route's goal frames 0-40 steps ahead, the only samples that show the
# approach to a goal close by. steps 6000: what 85 min of training holds at ~1.4 it/s. Other checkpoints:
#   v11: dataset=data/sim_dataset_v10.npz init_from=checkpoints/nomad_sim_v8.pth freeze_goal_encoder=true goal_alternatives=0.5 steps=2500 threads=1 out_dir=checkpoints/train_v11 export=checkpoints/train_v11/nomad_sim_v11.pth
#       (v11's dataset, the v5 data with the alternatives' goals down to 0.18 m from obstacles: python runners/make_dataset.py --recipe expert --rooms 128 --alt-goals 5 --alt-fov 270 --alt-goal-frames --alt-goal-clearance 0.18 --out data/sim_dataset_v10.npz)
#   v10: init_from=checkpoints/nomad_sim_v8.pth goal_alternatives=0.5 goal_pose_weight=0.5 goal_pose_max_dist=60 steps=2500 threads=1 out_dir=checkpoints/train_v10 export=checkpoints/train_v10/nomad_sim_v10.pth
#   v9: init_from=checkpoints/goal_pose_v8d60/nomad_goal_pose.pth freeze_goal_encoder=true goal_alternatives=0.5 steps=2500 threads=2 out_dir=checkpoints/train_v9 export=checkpoints/train_v9/nomad_sim_v9.pth
#       (v9's init_from: python runners/pretrain_goal.py init_from=checkpoints/train_v8/nomad_sim_v8.pth max_dist=60 steps=3000 out_dir=checkpoints/goal_pose_v8d60 export=checkpoints/goal_pose_v8d60/nomad_goal_pose.pth)
#   v8: init_from=checkpoints/train_v7/nomad_sim_v7.pth freeze_goal_encoder=true goal_alternatives=0.5 steps=2500 threads=2 out_dir=checkpoints/train_v8 export=checkpoints/train_v8/nomad_sim_v8.pth
#   v7: init_from=checkpoints/goal_pose_v5/nomad_goal_pose.pth freeze_goal_encoder=true goal_alternatives=0.5 steps=2500 threads=2 out_dir=checkpoints/train_v7 export=checkpoints/train_v7/nomad_sim_v7.pth
#       (v7's init_from: python runners/pretrain_goal.py steps=3000 out_dir=checkpoints/goal_pose_v5 export=checkpoints/goal_pose_v5/nomad_goal_pose.pth)
#   v6: init_from=checkpoints/nomad_sim_v5.pth goal_alternatives=0.7 steps=4000 out_dir=checkpoints/train_v6 export=checkpoints/nomad_sim_v6.pth
#   v4: dataset=data/sim_dataset_v4.npz goal_alternatives=0 init_from=checkpoints/nomad_sim_v2.pth steps=8000 out_dir=checkpoints/train_v4 export=checkpoints/nomad_sim_v4.pth
#   v3: dataset=data/sim_dataset_v2.npz explore_alternatives=false goal_alternatives=0 max_dist=20 init_from=checkpoints/train_v2/train_state.pt steps=5000 out_dir=checkpoints/train_v3 export=checkpoints/nomad_sim_v3.pth
#   v2: pad_start=false init_from='' steps=3500 out_dir=checkpoints/train_v2 export=checkpoints/nomad_sim_v2.pth (+ v3's dataset/explore/goal_alternatives/max_dist)
#   v1: dataset=data/sim_dataset.npz recipe=eager pad_start=false init_from='' steps=4000 export=checkpoints/nomad_sim_v1.pth (+ explore_alternatives=false goal_alternatives=0 max_dist=20)
dataset: data/sim_dataset_v5.npz
out_dir: checkpoints/train_v5
export: checkpoints/train_v5/nomad_sim_v5.pth   # outside the package: make train never rewrites a shipped file
pad_start: true
init_from: checkpoints/nomad_sim_v4.pth   # not shipped: python runners/fetch_checkpoint.py nomad_sim_v4
explore_alternatives: true
goal_alternatives: 0.5
max_dist: 40
recipe: fast
goal_aux_weight: 0.0   # > 0: a training-only goal-token head (GoalAuxHead, beyond NoMaD); 0 = the official loss
freeze_goal_encoder: false   # true: the goal encoder + compress_goal_enc stay as init_from has them (a pose-pretrained goal token, runners/pretrain_goal.py)
goal_pose_weight: 0.0   # > 0: the goal encoder trains, and + this x the goal-pose loss (runners/pretrain_goal.py's) on own-route pairs (beyond NoMaD)
goal_pose_max_dist: 60  # those pairs' goals lie 0..this many steps ahead
arch: {width_coefficient: 0.35, depth_coefficient: 0.35}
steps: 6000      # v5 ran 6,000 (v4: 8,000 in 90 min at threads=2 on a quiet 2-core machine)
batch_size: 32
lr: 3.0e-4
weight_decay: 0.01
warmup_steps: 100
alpha: 1.0e-4
goal_mask_prob: 0.5
ema_power: 0.75
num_diffusion_iters: 10
val_fraction: 0.05
val_every: 200
save_every: 100
max_minutes: 0
seed: 0
threads: 1        # 1: a second core stays free for evaluation; 2 OMP threads stall badly when the cores are shared
max_v: 0.31
rate_hz: 4.0
hydra:
  run: {dir: "${out_dir}/hydra"}
  output_subdir: null
  job: {chdir: false}
