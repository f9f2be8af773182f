# @package _global_
# Choosing the onboard BEV's margin for the Jackal-sized robot on BARN's val worlds (never the
# reported ones). The BEV inflates obstacles by robot radius + margin, rounded up to whole 5 cm
# cells (odg/mapping/bev.py inflation_kernel): for the 0.32 m disc, margin 0.05 is 8 cells
# (0.40 m) and margin 0.0 is 7 (0.35 m), so a gap between cylinders looks open to the selector and
# to MPPI's costmap from about 0.8 m or 0.7 m; BARN's narrowest gaps are ~0.72 m (conf/robot/
# jackal.yaml). 25 val worlds x 2 methods x 2 margins, cylinders on the map, seed 0: 100 episodes.
# Rule, fixed before the run, per method: the margin with the highest SR whose CR <= 0.05, ties
# to the larger margin (docs/barn.md).
#   python run.py -m +sweep=barn_val_margin hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: barn_val_margin
hydra:
  sweeper:
    params:
      method: odg_plus_geo,mppi
      mapper.bev.margin: 0.05,0.0
      env: barn
      robot: jackal
      env.world: range(2,250,10)
      episode: barn
      seed: 0
