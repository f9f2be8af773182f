# NoMaD's own rule: the PD controller tracks waypoint `episode.waypoint_index` of sample 0.
# Used by the baselines and the paper's ablation (no selected direction exists there).
_target_: odg.control.execution.Execution
sample: first
heading: sample
turn_in_place_deg: null
