# @package _global_
# memory.hidden_max_m with a person (hidden_val's rule (ii)): the people val offices with three
# crossings per route (procgen_val_people_seeds: env=procgen_val_dynamic, 10 val offices x 3
# paths x seeds 0-2, 72 episodes where the crossing fits), odg_people with and without it.
#   python run.py -m +sweep=hidden_val_people hydra/launcher=joblib hydra.launcher.n_jobs=2
# Not run to the end: hidden_val's rule (iii) failed first (caution steps 409 -> 255, not halved),
# so no outcome here could keep the option.
sweep_name: hidden_val_people
hydra:
  sweeper:
    max_batch_size: 100
    params:
      +memory.hidden_max_m: null,1.0
      method: odg_people
      env: procgen_val_dynamic
      env.seed: range(0,10)
      path: 1,2,3
      seed: 0,1,2
