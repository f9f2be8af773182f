"""Training and data generation for the NoMaD policy: recorded rooms (:mod:`~odg.training.datagen`,
:mod:`~odg.training.expert_data`), the dataset, the training loop, goal-pose pretraining and the
goal probe, and the closed-loop policy evaluation (:mod:`~odg.training.policy_eval`). It drives
the simulator and the planner; :mod:`odg.policy` (inference) never imports it."""
