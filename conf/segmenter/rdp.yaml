# Ramer-Douglas-Peucker segmentation (Eq. 1-2) of the planned path.
_target_: odg.planning.segment.segment_path
_partial_: true
epsilon: 0.15
