# @package _global_
# Replanning (beyond the paper): odg_full (plan once) against odg_replan on randobs (light,
# pushable post-map obstacles) and randobs_fixed (the same obstacles, immovable): 2 methods x
# 2 envs x 3 paths x 5 seeds = 60 episodes (docs/results/replan/).
# The reported run used the first checkpoint, so this sweep pins it; drop the policy line to run
# the default (v10).
#   python run.py -m +sweep=replan hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/replan --ci
# On the procedural benchmark: python run.py -m +sweep=procgen hydra.sweeper.params.method=odg_replan
defaults:
  - override /policy: nomad_sim_v1
sweep_name: replan
hydra:
  sweeper:
    params:
      method: odg_full,odg_replan
      env: randobs,randobs_fixed
      path: 1,2,3
      seed: range(0,5)
