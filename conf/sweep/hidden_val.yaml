# @package _global_
# odg_people's caution without phantom people (memory.hidden_max_m, odg/mapping/obstacle_memory.py):
# under sensors=realistic the walls the robot passes show as hidden tall cells 0.3-0.5 m off the
# overhead map (the pose error of the slipping drive), so the caution (0.1 m/s) acts with no person
# in the room: 409 of 5,244 steps on narrow_val's 60 realistic val episodes, 30 s of 70 on a traced
# randobs path-3 run. hidden_max_m 1.0: a group of hidden cells longer than 1 m is no person.
# Here: the 60 realistic val episodes of narrow_val (val and corner val offices x 3 path kinds,
# seed 0) with it; the runs without it are narrow_val's. With a person: +sweep=hidden_val_people.
# Rule, fixed before the run: kept in odg_people if (i) over these 60 episodes SR is no lower and
# CR no higher than without (each by more than 1 episode), (ii) on hidden_val_people's 72 people
# val episodes MCR is no higher and SR no lower (each by more than 1 episode), and (iii) the
# caution steps on these 60 episodes (no person in them) fall by at least half.
#   python run.py -m +sweep=hidden_val hydra/launcher=joblib hydra.launcher.n_jobs=2
# Result (docs/results/hidden_val/): SR 58 -> 57, CR 6 -> 4, caution steps 409 -> 255 of ~5,200:
# (iii) fails, so the option is not kept.
sweep_name: hidden_val
defaults:
  - override /sensors: realistic
hydra:
  sweeper:
    max_batch_size: 100
    params:
      +memory.hidden_max_m: 1.0
      method: odg_people
      env: procgen_val,procgen_val_corner
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0
