# No local planner: the policy (NoMaD samples -> execution -> PD) drives, as in the paper.
