# No obstacle memory: the selector sees the current frame's BEV only (the paper, §3.3.2).
