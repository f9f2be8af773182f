# @package _global_
# odg_people_ahead (odg_people replanning when its route ahead is blocked; chosen on val by
# +sweep=blocked_val) on every reported set of the safety targets (docs/safety.md), seed 0 and
# seeds 0-9 as each set's own sweep; the other rows are those sets' archived runs
# (docs/results/people_ahead/, tables joined with --with). Resumable, two workers:
#   python run.py -m +sweep=people_ahead hydra/launcher=joblib hydra.launcher.n_jobs=2                                           # randobs with a person, 10 seeds x 3 paths
#   python run.py -m +sweep=people_ahead env=randobs sweep_name=people_ahead_randobs hydra/launcher=joblib hydra.launcher.n_jobs=2  # no person
#   python run.py -m +sweep=people_ahead env=randobs_fixed sweep_name=people_ahead_randobs_fixed hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead env=randobs env.post_map_obstacles.reseed_per_episode=true sweep_name=people_ahead_reseed hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead env=procgen_dynamic 'env.seed=range(0,30)' seed=0 sweep_name=people_ahead_procgen_dynamic hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead env=procgen 'env.seed=range(0,30)' seed=0 sweep_name=people_ahead_procgen hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead sensors=realistic env=randobs sweep_name=people_ahead_randobs_realistic hydra/launcher=joblib hydra.launcher.n_jobs=2
# under sensors=realistic, the sensed plan clearing a noise cell under the robot at the start, dead reckoning
# and localizer=map (kept for this method by +sweep=localizer_ahead_val):
#   python run.py -m +sweep=people_ahead sensors=realistic env=randobs sweep_name=people_ahead_randobs_realistic_fp hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead sensors=realistic env=randobs localizer=map sweep_name=people_ahead_localizer_randobs hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead sensors=realistic env=procgen 'env.seed=range(0,30)' seed=0 localizer=map sweep_name=people_ahead_localizer_procgen hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=people_ahead sensors=realistic env=procgen 'env.seed=range(0,30)' seed=0 sweep_name=people_ahead_procgen_realistic hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python run.py -m +sweep=barn_people method=odg_people_ahead sweep_name=people_ahead_barn hydra/launcher=joblib hydra.launcher.n_jobs=2
sweep_name: people_ahead
hydra:
  sweeper:
    params:
      method: odg_people_ahead
      env: randobs_dynamic
      path: 1,2,3
      seed: range(0,10)
