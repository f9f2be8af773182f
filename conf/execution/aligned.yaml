# Execute the sample whose waypoint is best aligned (cosine) with the guidance direction
# (d̂_trav for the full method); its waypoint is tracked as it is.
_target_: odg.control.execution.Execution
sample: aligned
heading: sample
turn_in_place_deg: null
