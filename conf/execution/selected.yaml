# d̂_trav reaches the controller (§3.3.2, last sentence): the best-aligned sample is executed
# and, when the selector deviated from d̂, its waypoint is turned onto d̂_trav (same length).
_target_: odg.control.execution.Execution
sample: aligned
heading: selected
turn_in_place_deg: null
