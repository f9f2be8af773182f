# BARN (Benchmark Autonomous Robot Navigation, the ICRA challenge; Daffan/the-barn-challenge, MIT;
# data in odg/worlds/barn): the benchmark's course with every cylinder present when the overhead
# map is made. env.world=K (0-249) builds world K from the committed data (obstacle centres and the
# benchmark's reference path); env.world_file=<path> imports any BARN-format Gazebo .world file
# (odg/sim/gazebo_world.py; set env.world to its number: world_260.world -> env.world=260, so the
# env's name barn_<world> tells worlds apart; a file without a number keeps the given one).
#   python run.py method=odg_full env=barn env.world=0 episode=barn
#   python run.py method=mppi env=barn env.world_file=/path/world_260.world env.world=260 episode=barn
#
# Geometry, Gazebo frame (the benchmark's run script): cylinders of radius 0.075 m on a 0.15 m grid,
# the field x in [-4.5, 0]; columns 0 and 29 and row 0 are the boundary walls; the side walls end at
# y = 9.525, the top is open. Each cylinder is a 1 m cylinder centred at z = 0: 0.5 m above the
# ground plane (the imported height). Start (-2.25, 3.0) facing +y, goal 10 m ahead (-2.25, 13.0).
#
# The project's frame is the room's: x_room = x_gazebo + 5.5, y_room = y_gazebo (offset below). The
# room (6.5 x 14.5 m) is a fence around the course, not part of it: 1 m beyond each side wall and
# 1.5 m beyond the goal, so the field's top stays open as in BARN (past y = 9.6 the robot leaves the
# walls' corridor into open floor) and no room wall touches anything of the benchmark; the boundary
# cylinders themselves are the course's walls. In this frame: field x in [1.0, 5.5], y in [0, 9.6];
# start (3.25, 3.0) at 90 deg; goal (3.25, 13.0). Cylinder centres fall on 5 cm cell centres.
name: barn_${.world}
world: 0                  # BARN world, 0-249 (the committed data)
world_file: null          # a BARN-format Gazebo .world file instead (any path)
generator:
  _target_: odg.sim.gazebo_world.barn_layout
  world: ${..world}
  world_file: ${..world_file}
  mapped: true            # the field's cylinders are on the overhead map (barn_unmapped: false)
  offset: [5.5, 0.0]      # room = Gazebo + offset (m)
  room_size: [6.5, 14.5]  # m
  wall_height: 1.0        # the fence (m)
  start: [-2.25, 3.0, 90]  # Gazebo frame: x, y, yaw_deg (the benchmark's)
  goal: [-2.25, 13.0]      # Gazebo frame (the benchmark's)
  # Three ceiling depth cameras on the course axis (x = 3.25), each above one third of the room,
  # fused as env=corridor (odg/eval/episode.py::build_map: occupied wins, any camera's free fills
  # unknown). Mounted 3.5 m up, wide-angle 110 deg x 93 deg (640 x 480, 4:3): each sees 10.0 x 7.4 m
  # of floor, and at the cylinders' tops (0.5 m) 8.6 x 6.3 m, so together they cover the whole room
  # with 1.5 m of overlap at the floor; the middle one looks straight down on the obstacle field
  # (y 5-9.6), keeping the occlusion shadows behind the cylinders short. Tried at 3.0 m: the fused
  # map of 2 of 5 worlds (140, 245) had no route for the 0.32 m Jackal disc; at 3.5 m all 5 had one.
  overhead_cameras:
    - {position: [3.25, 2.4167], height: 3.5, hfov_deg: 110, width: 640, height_px: 480}
    - {position: [3.25, 7.25], height: 3.5, hfov_deg: 110, width: 640, height_px: 480}
    - {position: [3.25, 12.0833], height: 3.5, hfov_deg: 110, width: 640, height_px: 480}
