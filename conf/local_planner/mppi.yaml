# MPPI local planner (beyond the paper; odg/control/mppi.py, optimiser: pytorch-mppi). It follows
# the loop's active waypoint on the onboard BEV (+ the obstacle memory when memory=rolling) and
# commands (v, w) directly. Values chosen on env=procgen_val only (never on eval offices or the
# paper's paths); see the README section "Classical baseline: MPPI".
_target_: odg.control.mppi.MPPIPlanner
max_v: ${robot.max_v}
max_w: ${robot.max_w}
v_min: 0.0                # no reversing: the onboard camera looks forward only
horizon: 12               # steps of the control period (0.25 s): 3 s, 0.93 m at max_v
num_samples: 256          # sampled control sequences per cycle (81 of them the fixed primitives below)
iterations: 1             # MPPI updates per cycle (the solution is warm-started from the last cycle)
temperature: 0.1          # lambda: softmax temperature of the sample weights (cost units)
gamma: 0.015              # weight of MPPI's action term u^T Sigma^-1 eps (Nav2's gamma; lambda pulls v to 0)
primitives_v: [0.0, 0.5, 1.0]   # lattice rollouts: (this fraction of max_v, ...
primitives_w: 9           # ... one of this many turn rates in [-max_w, max_w]; 0: no lattice) ...
primitives_turn_steps: [3, 6, 12]  # ... held this many steps, then max_v straight on (12 = an arc)
noise_v: 0.1              # sampling std of v (m/s)
noise_w: 0.8              # sampling std of w (rad/s)
# cost (odg/control/mppi.py module doc; distances in m)
w_goal: 1.0               # mean over the rollout of the BEV-geodesic distance to the active waypoint
w_terminal: 2.0           # the same distance at the rollout's end
w_heading: 0.1            # 1 - cos(bearing to the waypoint - heading), while farther than heading_radius
heading_radius: 0.3       # m
w_collision: 100.0        # per step with the footprint on an (inflated) BEV obstacle cell
w_clearance: 0.5          # per step, x exp(-clearance_decay * distance to the nearest obstacle cell)
clearance_decay: 10.0     # 1/m
w_unknown: 0.05           # per step on an unknown cell (occlusion, outside the 70 deg view) or off the grid
unknown_factor: 1.0       # geodesic distance: cost factor of crossing an unknown cell (free: 1)
obstacle_factor: 50.0     # ... of crossing an obstacle cell (finite: the field exists from inside one)
inflation_factor: 2.0     # ... x (1 + this x exp(-clearance_decay * d)) near obstacles: detours keep distance
w_smooth: 0.2             # squared change of (v / max_v, w / max_w) between steps
log_rollouts: 2           # lowest-cost rollouts logged per step besides the plan (episode.json log.rollouts)
threads: 1                # torch threads while planning (tiny tensors; null: leave torch's setting)
