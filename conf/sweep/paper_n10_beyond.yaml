# @package _global_
# The rows beyond the paper on the 10-seed paper protocol: odg_full_guidance_only, odg_plus and
# odg_plus_geo on Env-RandObs, 3 paths x 10 seeds = 90 episodes. Same sweep_name as
# +sweep=paper_n10, so both land in multirun/paper_n10 and one tables run covers the 330 episodes
# of docs/results/paper_n10/:
#   python run.py -m +sweep=paper_n10 hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=paper_n10_beyond hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python runners/tables.py multirun/paper_n10 --archive --out docs/results/paper_n10
sweep_name: paper_n10
hydra:
  sweeper:
    params:
      method: odg_full_guidance_only,odg_plus,odg_plus_geo
      env: randobs
      path: 1,2,3
      seed: range(0,10)
