# @package _global_
# Choosing the planning disc of robot=jackal_box (the Jackal's 0.508 x 0.430 m box as the
# simulated body) on BARN's val worlds, never the reported ones. Candidates: 0.215 m (the box's
# inscribed disc: half its width), 0.25 and 0.28. A fourth, 0.32 m (robot=jackal's disc), was in
# the first launch and dropped part way to save time; its 23 episodes are archived as
# docs/results/barn/val_jackal_box/radius0.32_partial and are not part of the rule. With the
# shipped BEV margin 0.05 the BEV inflates by 6, 6 and 7 cells of 5 cm; the planner keeps its
# centre line robot.radius from every occupied cell. 25 val worlds x 2 methods x 3 radii, cylinders on the map, seed 0: 150 episodes.
# Rule, fixed before the run, one radius for both methods: the radius with the highest SR (pooled
# over odg_plus_geo and MPPI) whose pooled CR <= 0.05, ties to the larger radius (docs/barn.md).
#   python run.py -m +sweep=barn_val_jackal_box hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: barn_val_jackal_box
hydra:
  sweeper:
    params:
      robot: jackal_box
      robot.radius: 0.28,0.25,0.215
      method: odg_plus_geo,mppi
      env: barn
      env.world: range(2,250,10)
      episode: barn
      seed: 0
