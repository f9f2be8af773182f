# No correction: the pose is tracked by odometry from the known start (the paper, §3.3.1).
