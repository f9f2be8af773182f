# @package _global_
# BARN's reported 50 worlds (0, 5, ..., 245) with the Jackal's box as the simulated body
# (conf/robot/jackal_box.yaml; its planning disc chosen on +sweep=barn_val_jackal_box), both
# variants, 2 seeds, under the benchmark's rules, for the two methods with an obstacle memory
# (the ones that meet the TurtleBot targets): 2 x 2 x 50 x 2 = 400 episodes. The paper's four
# methods: add method=nomad,navidiffusor,odg_noca,odg_full (and e.g. seed=0 env=barn_unmapped):
# keys given on the command line replace the sweep's params.
#   python run.py -m +sweep=barn_jackal_box hydra/launcher=joblib hydra.launcher.n_jobs=2   (resumable)
# The order of the params is the order the episodes run (the first varies slowest): seed 0 of both
# variants finishes before seed 1 begins.
sweep_name: barn_jackal_box
hydra:
  sweeper:
    max_batch_size: 100
    params:
      robot: jackal_box
      seed: 0,1
      env: barn,barn_unmapped
      env.world: range(0,250,5)
      method: odg_plus_geo,mppi
      episode: barn
