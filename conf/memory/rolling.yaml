# Obstacle memory (beyond the paper; odg/mapping/obstacle_memory.py): past BEV frames registered
# by odometry, so an obstacle that leaves the 70° view or enters the depth gate stays known.
_target_: odg.mapping.obstacle_memory.ObstacleMemory
memory_s: 10.0            # forget a cell not seen for this long (~3 m at max_v = 0.31 m/s)
size_m: 30.0              # memory square centred at the start (covers every room here)
margin: ${mapper.bev.margin}
