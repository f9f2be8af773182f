# Plan once on the overhead map, as the paper (§3.1): the episode loop never replans.
_target_: odg.planning.replan.NoReplanner
