# @package _global_
# Replanning (beyond the paper): odg_full (plan once) against odg_replan on randobs (light,
# pushable post-map obstacles) and randobs_fixed (the same obstacles, immovable).
#   python run.py -m +sweep=replan hydra/launcher=joblib hydra.launcher.n_jobs=2   (60 episodes)
#   python runners/tables.py multirun/replan --ci
# On the procedural benchmark: python run.py -m +sweep=procgen hydra.sweeper.params.method=odg_replan
sweep_name: replan
hydra:
  sweeper:
    params:
      method: odg_full,odg_replan
      env: randobs,randobs_fixed
      path: 1,2,3
      seed: range(0,5)
