# NaviDiffusor-style point-goal cost on the metric last waypoint (paper §4.1.3), same eta and
# guided steps as the direction cost so the two differ only in the cost.
_target_: odg.guidance.goal.GoalGuidance
weight: 0.05
step_size: 1.0
guide_steps: 3
