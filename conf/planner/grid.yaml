# Grid planner with a Nav2-like decaying inflation cost (see odg/planning/global_planner.py).
_target_: odg.planning.global_planner.plan_path
_partial_: true
robot_radius: ${robot.radius}
inflation_radius: 0.45
cost_scaling: 3.0
inflation_weight: 4.0
unknown_is_lethal: true
