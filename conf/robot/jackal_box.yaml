# The BARN benchmark's robot as a box: a Clearpath Jackal's 0.508 x 0.430 m footprint is the
# simulated body (contacts are the box's, odg/sim/world.py RobotSpec.footprint), and `radius` is
# only the disc the stack plans, inflates and checks with (planner, onboard BEV, replanner, MPPI's
# costmap, the true-scene raster of l).
#   python run.py method=mppi env=barn env.world=0 episode=barn robot=jackal_box
# Why a box: robot=jackal simulates the 0.32 m disc that (nearly) contains the box, and plans with
# it; the BEV then inflates a cylinder by 0.40 m, and gaps BARN sizes for the Jackal look closed
# (docs/barn.md: the Jackal misses were contact-free stalls on worlds 125-245). With the true body,
# a planning disc smaller than the body's circumscribed one (0.333 m) is a stated risk that the
# contacts measure: the box reaches 0.215 m to the sides, 0.254 m ahead and behind, 0.333 m on the
# diagonals, so only its corners can touch what the disc keeps clear of, when it turns near a
# cylinder. The disc was chosen on BARN's val worlds (conf/sweep/barn_val_jackal_box.yaml; rule fixed
# before the run: the radius with the highest SR pooled over odg_plus_geo and MPPI whose pooled
# CR <= 0.05, ties to the larger). 25 val worlds, cylinders on the map, seed 0, SR / CR pooled:
# 0.215 m 0.96 / 0.02, 0.25 m 0.90 / 0.10, 0.28 m 0.78 / 0.06 (docs/results/barn/val_jackal_box/).
# 0.215 m is the box's inscribed disc: with the shipped BEV margin 0.05 the BEV inflates by 6 cells
# (0.30 m), as at 0.25 m; the global planner keeps the centre line 0.215 m off every occupied cell.
_target_: odg.sim.world.RobotSpec
footprint: [0.508, 0.430]
radius: 0.215
# height, mass, max_v, max_w as robot=jackal (conf/robot/jackal.yaml says why each).
height: 0.13
mass: 17.0
max_v: 0.31
max_w: 1.9
