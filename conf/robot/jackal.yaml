# The BARN benchmark's robot size: a Clearpath Jackal (footprint 0.508 x 0.430 m, 17 kg, 2.0 m/s top
# speed), as the disc the project's robot is (odg/sim/world.py RobotSpec: a cylinder body).
#   python run.py method=odg_full env=barn env.world=0 episode=barn robot=jackal
_target_: odg.sim.world.RobotSpec
# Disc radius 0.32 m: the circumscribed circle (half the diagonal, 0.333 m) less 1.3 cm. The
# circumscribed disc is the safe one (a run it finishes untouched the box finishes untouched in any
# orientation), the inscribed 0.215 m disc would leave the corners 11.8 cm outside the body and count
# none of their contacts. BARN's narrowest gaps (~0.72 m between cylinder surfaces, checked on a 1 cm
# raster) pass the 0.666 m circumscribed disc, but the project's 5 cm rasters (the true-scene raster
# of l and the planner's map: a 0.15 m cylinder is a 3 x 3-cell square) close them at 0.333 m in 39
# of the 250 worlds (true-scene bottleneck clearance 0.325-0.328 m there; every world has >= 0.325 m),
# so those episodes could not even be planned. 0.32 m is the largest disc, to the centimetre, that the
# 5 cm rasters pass in all 250; the box's corners stick out of it by at most 1.3 cm, on the diagonals.
# robot.radius=0.333 gives the circumscribed disc (39 worlds then fail at planning).
radius: 0.32
# Height 0.13 m: contacts on BARN do not depend on it (every obstacle stands on the floor, 0.5 m
# cylinders, 1 m fence). The onboard camera (conf/camera/oakd.yaml: 0.18 m ahead of the centre, i.e.
# inside this disc, 0.25 m up, the image's bottom row 37.7 deg down) must not see the body: at 0.15 m
# the body's top hides 500 of its 19,200 pixels, at 0.20 m 6,500; at 0.13 m none.
height: 0.13
mass: 17.0
# max_v 0.31 m/s, not the Jackal's 2.0: the NoMaD policy's waypoints are in units of max_v / rate
# (odg/policy/actions.py metres_per_unit; NoMaD's deployment: 0.2-0.31 m/s at 4 Hz), and policy=nomad_sim
# was trained at 0.31 m/s and 4 Hz (conf/train.yaml), so at 2.0 m/s its predicted geometry would be
# stretched 6.5x (an avoidance curve meant for 0.3 m ahead drawn 2 m ahead, 0.5 m per 0.25 s control
# step through 0.7 m gaps) and every speed-derived constant of the stack (the selector's near range,
# the replanner's stall rule, MPPI's horizon) is set for it. A lower top speed than the hardware's is
# always drivable. BARN's t_opt uses its robot's 2 m/s; the project's barn_score uses this max_v
# (records say which), so its scores are not the benchmark's numbers.
max_v: 0.31
# max_w 1.9 rad/s as the TurtleBot 4 and NoMaD's deployment config: the PD law (w = atan(dy/dx)/dt,
# clipped) and the policy's training data turn at most this fast; the Jackal can turn faster.
max_w: 1.9
