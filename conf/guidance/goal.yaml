# NaviDiffusor-style point-goal cost on the metric last waypoint (paper §4.1.3), same eta and
# guided steps as the direction cost so the two differ only in the cost.
_target_: odg.guidance.goal.GoalGuidance
weight: 0.05
step_size: 1.0
guide_steps: 3
autograd: false   # true: autograd instead of the closed-form gradient (bit-exact replays of older runs with policy.engine=exact)
