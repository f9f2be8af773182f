# The paper's 9.2 x 5.2 m small office (§4.1): tables, chairs, a cabinet and a waste bin.
# Everything here is present when the overhead map is built.
name: noobs
room: {size: [9.2, 5.2], wall_height: 2.5, wall_thickness: 0.1}
# overhead_camera omitted: one is placed above the room centre, high enough to see all of it.
furniture:
  - {kind: table, center: [2.5, 1.6], size: [1.4, 0.7], height: 0.75, yaw_deg: 0}
  - {kind: chair, center: [2.5, 2.25], size: [0.45, 0.45], height: 0.9, yaw_deg: 90}
  - {kind: table, center: [5.6, 3.4], size: [1.6, 0.8], height: 0.75, yaw_deg: 0}
  - {kind: chair, center: [5.6, 2.7], size: [0.45, 0.45], height: 0.9, yaw_deg: -90}
  - {kind: table, center: [7.7, 1.35], size: [1.2, 0.7], height: 0.75, yaw_deg: 0}
  - {kind: chair, center: [7.7, 2.0], size: [0.45, 0.45], height: 0.9, yaw_deg: 90}
  - {kind: cabinet, center: [0.35, 4.4], size: [0.5, 1.0], height: 1.2, yaw_deg: 0}
  - {kind: bin, center: [8.75, 0.45], radius: 0.15, height: 0.4}
post_map_obstacles:
  fixed: []
  random: {count: 0, seed: 0, near_path: true, min_clearance_to_start_goal: 0.8}
paths:
  # 1: a short direct route
  - {start: [1.2, 3.6, 0], goal: [3.9, 3.6]}
  # 2: a route with one turn around the first table
  - {start: [1.0, 0.7, 0], goal: [4.0, 2.8]}
  # 3: a long multi-segment route across most of the room
  - {start: [0.8, 0.6, 0], goal: [8.4, 4.5]}
