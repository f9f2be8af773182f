# An 18 x 5.2 m office corridor (beyond the paper's single 9.2 x 5.2 m room): desks, cabinets,
# benches and bins along both walls and a stand-up table mid-corridor. Three ceiling depth
# cameras on the corridor axis, each seeing only a third of it: M is their fusion
# (odg/eval/episode.py::build_map: occupied wins, any camera's free fills unknown).
# Everything here is present when the overhead map is built; no post-map obstacles.
name: corridor
room: {size: [18.0, 5.2], wall_height: 2.5, wall_thickness: 0.1}
# Ceiling mount at 2.8 m (a typical office ceiling height is 2.7-3.0 m) with a wide-angle lens
# (110 deg x 93 deg, 4:3): each sees the corridor's full width but only ~8 m of its length at the
# floor (2 x 2.8 m x tan 55 deg), less at furniture height; neighbours overlap by ~2 m.
overhead_cameras:
  - {position: [3.0, 2.6], height: 2.8, hfov_deg: 110, width: 640, height_px: 480}
  - {position: [9.0, 2.6], height: 2.8, hfov_deg: 110, width: 640, height_px: 480}
  - {position: [15.0, 2.6], height: 2.8, hfov_deg: 110, width: 640, height_px: 480}
furniture:
  # south wall (y = 0)
  - {kind: table, center: [3.0, 0.45], size: [1.6, 0.7], height: 0.75, yaw_deg: 0}
  - {kind: chair, center: [3.0, 1.1], size: [0.45, 0.45], height: 0.9, yaw_deg: 90}
  - {kind: cabinet, center: [6.0, 0.3], size: [1.0, 0.5], height: 1.2, yaw_deg: 0}
  - {kind: bin, center: [8.9, 0.3], radius: 0.15, height: 0.4}
  - {kind: table, center: [12.5, 0.45], size: [1.4, 0.7], height: 0.75, yaw_deg: 0}
  - {kind: chair, center: [12.5, 1.1], size: [0.45, 0.45], height: 0.9, yaw_deg: 90}
  - {kind: box, center: [16.0, 0.3], size: [1.4, 0.45], height: 0.45, yaw_deg: 0}     # bench
  # north wall (y = 5.2)
  - {kind: cabinet, center: [1.2, 4.9], size: [1.2, 0.5], height: 1.2, yaw_deg: 0}
  - {kind: box, center: [5.0, 4.95], size: [1.6, 0.45], height: 0.45, yaw_deg: 0}     # bench
  - {kind: table, center: [10.0, 4.75], size: [1.6, 0.8], height: 0.75, yaw_deg: 0}
  - {kind: chair, center: [10.0, 4.0], size: [0.45, 0.45], height: 0.9, yaw_deg: -90}
  - {kind: cabinet, center: [14.5, 4.95], size: [1.0, 0.5], height: 1.2, yaw_deg: 0}
  - {kind: bin, center: [17.6, 4.85], radius: 0.15, height: 0.4}
  # mid-corridor stand-up table
  - {kind: table, center: [8.0, 2.5], size: [1.2, 0.8], height: 1.0, yaw_deg: 0}
post_map_obstacles:
  fixed: []
  random: {count: 0, seed: 0, near_path: true, min_clearance_to_start_goal: 0.8}
paths:
  # 1: a short direct route, under the first camera only
  - {start: [1.0, 2.6, 0], goal: [4.5, 2.6]}
  # 2: a route with one turn around the mid-corridor table
  - {start: [6.0, 1.6, 0], goal: [10.0, 3.2]}
  # 3: a long multi-segment route along the whole corridor (needs all three cameras)
  - {start: [0.8, 1.6, 0], goal: [17.2, 3.6]}
