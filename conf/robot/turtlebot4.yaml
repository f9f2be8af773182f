# TurtleBot 4-like differential drive; max_v / max_w as NoMaD's deployment robot config.
_target_: odg.sim.world.RobotSpec
radius: 0.17
height: 0.35
mass: 3.3
max_v: 0.31
max_w: 1.9
