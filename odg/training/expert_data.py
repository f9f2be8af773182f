"""Training data v2: DART-style expert demonstrations that teach avoidance and recovery.

Why v1 (:mod:`odg.training.datagen`) was weak: its trajectories never came near a wall, never
showed a recovery, held no clutter and were driven at about a third of the speed and turn rate
that the deployment PD controller commands. Here, per room:

* **clutter on and beside the routes**: boxes, bins and chairs placed on planned routes
  between random free points (as Env-RandObs places its post-map obstacles), which the expert
  sees, because it plans on the true scene;
* **starts near obstacles, facing them** (a share of the starts), so the data holds turning
  away and recovering;
* **several goals per start**, so one view carries several futures (NoMaD's multimodality
  comes from its data);
* **the expert drives as the deployment does**: NoMaD's PD law (:func:`~odg.control.pd.pd_control`)
  on a look-ahead point of the planned path, i.e. full speed and the same turn rates;
* **DART** (Laskey et al. 2017): the executed command is the expert's plus Ornstein-Uhlenbeck
  noise, but the label of every step is the expert's own noise-free 8-step rollout from the
  pose the noisy robot reached, so the data shows the correction back to the route.

Each step stores the onboard RGB frame (96x96, the deployment resize), the true pose, and the
label positions ``(8, 2)`` in metres in the robot frame at that step.

With ``alt_goals = K > 0`` (v4) every step also stores ``alt_labels (K, 8, 2)``: the expert's
rollout from the same pose toward K other free goals 1.5-3 m away, one per sector of the
half-plane ahead (:func:`sector_goals`), re-drawn and re-planned on the true scene every
``alt_replan_every`` steps (NaN where no route exists). One view then carries several
futures everywhere, not only at the shared start of a start's routes: the multimodality that
NoMaD's exploration mode learns from its human data. The alternatives draw from their own random
stream, so frames, poses and labels are v2's, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from odg.control.pd import pd_control
from odg.errors import OdgError
from odg.planning.global_planner import inflated_costmap, plan_path
from odg.planning.waypoints import body_xy
from odg.training.datagen import cell_of, clearance_at, integrate_unicycle as integrate, resize_frame, sample_free_cell
from odg.sim.groundtruth import scene_grid
from odg.sim.layout import Layout, Obstacle
from odg.sim.procgen import generate_office
from odg.sim.world import OnboardCameraSpec, RobotSpec, World


@dataclass(frozen=True)
class ExpertDataConfig:
    rate_hz: float = 4.0
    horizon: int = 8
    starts_per_room: int = 3
    goals_per_start: int = 3
    max_steps_per_traj: int = 100
    min_goal_dist: float = 1.5
    clearance: float = 0.3  # ordinary starts and goals: at least this far (centre) from obstacles
    near_start_frac: float = 0.4  # share of starts placed close to an obstacle, facing it
    near_clearance: tuple[float, float] = (0.21, 0.30)  # centre clearance of a near start (for the TurtleBot 4's radius)
    clutter: tuple[int, int] = (1, 4)  # boxes/bins/chairs added per room, on or beside routes
    lookahead: tuple[float, float] = (0.25, 0.55)  # m along the path
    speed_frac: tuple[float, float] = (0.8, 1.0)  # of max_v
    noise_prob: float = 0.7  # share of trajectories driven with DART noise
    noise_w: tuple[float, float] = (0.3, 1.0)  # OU noise std on w (rad/s)
    noise_v_frac: float = 0.25  # multiplicative noise std on v
    substeps: int = 5
    alt_goals: int = 0  # v4: per trajectory, labels toward this many other goals too (0: v2's data)
    alt_replan_every: int = 4  # steps between re-plans of the alternative routes from the current pose
    alt_fov_deg: float = 180.0  # the alternatives' goals: one per equal sector of this fan about the heading
    alt_range: tuple[float, float] = (1.5, 3.0)  # m from the robot
    alt_goal_frames: bool = False  # v5: also render each alternative's goal view (goal-conditioned samples)
    # the alternatives' goals: at least this far (centre) from obstacles; None = ``clearance`` (v5).
    # The goal trials' goals need only the planner's robot radius (8 of trials 500-539 lie under 0.3).
    alt_goal_clearance: float | None = None


def _plan(grid, a, b, robot_radius: float):
    try:
        return plan_path(grid, a, b, robot_radius=robot_radius).points
    except OdgError:  # unreachable pair or a point in a lethal cell: the caller draws another
        return None


def expert_command(pose: np.ndarray, path: np.ndarray, lookahead: float, speed: float, robot: RobotSpec,
                   dt: float) -> tuple[float, float]:
    """NoMaD's PD law on the path point ``lookahead`` metres past the closest one (turning on
    the spot when that point is behind), capped at ``speed``."""
    d = np.linalg.norm(path - pose[:2], axis=1)
    i = int(np.argmin(d))
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path[i:], axis=0), axis=1))])
    target = path[min(i + int(np.searchsorted(s, lookahead)), len(path) - 1)]
    bx, by = body_xy(pose, target)
    if np.hypot(bx, by) < 0.05:  # at the goal
        return 0.0, 0.0
    if bx <= 0.05:  # behind or beside: turn on the spot toward it
        return 0.0, math.copysign(robot.max_w, by)
    v, w = pd_control((bx, by), dt=dt, max_v=robot.max_v, max_w=robot.max_w)
    return min(v, speed), w


def expert_rollout(pose: np.ndarray, path: np.ndarray, lookahead: float, speed: float, robot: RobotSpec,
                   dt: float, horizon: int, substeps: int) -> np.ndarray:
    """The label: the expert's noise-free next ``horizon`` positions, metres, robot frame at ``pose``."""
    p = pose.copy()
    out = np.empty((horizon, 2))
    for k in range(horizon):
        p = integrate(p, *expert_command(p, path, lookahead, speed, robot, dt), dt, substeps)
        out[k] = p[:2]
    return body_xy(pose, out)


def add_clutter(layout: Layout, rng: np.random.Generator, cfg: ExpertDataConfig,
                robot: RobotSpec = RobotSpec()) -> tuple[Layout, list]:
    """The room with 'clutter' items placed on planned routes (inflated by ``robot``'s radius)
    between random free points; returns the layout and the routes' endpoint pairs (used as
    start/goal pairs later)."""
    grid = scene_grid(layout)
    clear = inflated_costmap(grid, robot_radius=robot.radius).clearance_m
    res, origin = grid.resolution, grid.origin_xy
    placed: list[Obstacle] = []
    pairs = []
    W, D = layout.room.size
    for _ in range(int(rng.integers(cfg.clutter[0], cfg.clutter[1] + 1))):
        for _try in range(20):
            a = sample_free_cell(clear >= cfg.clearance, origin, res, rng)
            b = sample_free_cell(clear >= cfg.clearance, origin, res, rng)
            if a is None or b is None or np.linalg.norm(a - b) < 2.5:
                continue
            route = _plan(grid, a, b, robot.radius)
            if route is None or len(route) < 4:
                continue
            seg = np.linalg.norm(np.diff(route, axis=0), axis=1)
            s = np.concatenate([[0.0], np.cumsum(seg)])
            u = rng.uniform(0.35, 0.65) * s[-1]
            j = min(int(np.searchsorted(s, u)), len(route) - 1)
            t = route[min(j + 1, len(route) - 1)] - route[max(j - 1, 0)]
            t = t / (np.linalg.norm(t) + 1e-9)
            c = route[j] + np.array([-t[1], t[0]]) * rng.normal(0.0, 0.15)
            size = float(rng.uniform(0.3, 0.5))
            kind = rng.choice(["box", "bin", "chair"], p=[0.5, 0.3, 0.2])
            cc = (float(c[0]), float(c[1]))
            if kind == "bin":
                o = Obstacle("bin", cc, float(rng.uniform(0.35, 0.7)), radius=size / 2)
            elif kind == "chair":
                o = Obstacle("chair", cc, 0.9, size=(0.45, 0.45), yaw_deg=float(rng.uniform(0, 360)))
            else:
                o = Obstacle("box", cc, float(rng.uniform(0.3, 0.9)), size=(size, size), yaw_deg=float(rng.uniform(0, 90)))
            fp = o.footprint()
            if fp.min() < 0.1 or fp[:, 0].max() > W - 0.1 or fp[:, 1].max() > D - 0.1:
                continue
            if min(np.linalg.norm(np.subtract(o.center, e)) for e in (a, b)) < 0.6:
                continue
            if any(np.hypot(*np.subtract(o.center, f.center)) < o.bounding_radius() + f.bounding_radius() + 0.05
                   for f in list(layout.furniture) + placed):
                continue
            placed.append(o)
            pairs.append((a, b))
            break
    return replace(layout, furniture=tuple(layout.furniture) + tuple(placed)), pairs


def sector_goals(pose: np.ndarray, clear: np.ndarray, origin, res, rng: np.random.Generator,
                 cfg: ExpertDataConfig) -> list:
    """One free goal per sector of the half-plane ahead (``cfg.alt_goals`` equal sectors of
    ±``alt_fov_deg``/2 about the heading), ``alt_range`` metres away and at least
    ``alt_goal_clearance`` from obstacles; None where a sector has none. Where the room is open, the routes to them part (left, ahead, right); in a corridor
    they all start along it: a fan only where the room offers one."""
    k = cfg.alt_goals
    min_clear = cfg.clearance if cfg.alt_goal_clearance is None else cfg.alt_goal_clearance
    half = math.radians(cfg.alt_fov_deg) / 2
    edges = np.linspace(-half, half, k + 1)
    out = []
    for j in range(k):
        goal = None
        for _try in range(12):
            a = pose[2] + rng.uniform(edges[j], edges[j + 1])
            d = rng.uniform(*cfg.alt_range)
            xy = pose[:2] + d * np.array([math.cos(a), math.sin(a)])
            if clearance_at(clear, xy, origin, res) >= min_clear:
                goal = xy
                break
        out.append(goal)
    return out


def _goal_view(world: World, path, goal_frames: list) -> int:
    """Render the view at the end of ``path`` facing along its last segment (as the goal image
    of ``runners/eval_policy.py``'s goal trials), append it to ``goal_frames``, return its index
    (-1 for no path). The caller's next ``set_pose`` puts the robot back."""
    if path is None or len(path) < 4:
        return -1
    d = path[-1] - path[-4]
    world.set_pose(float(path[-1][0]), float(path[-1][1]), math.atan2(d[1], d[0]))
    goal_frames.append(resize_frame(world.onboard_frame().rgb))
    return len(goal_frames) - 1


def _remaining(pose: np.ndarray, path: np.ndarray) -> float:
    """Route length (m) from ``pose`` to the end of ``path``, via its closest point."""
    i = int(np.argmin(np.linalg.norm(path - pose[:2], axis=1)))
    return float(np.linalg.norm(path[i] - pose[:2]) + np.linalg.norm(np.diff(path[i:], axis=0), axis=1).sum())


def _near_start(clear: np.ndarray, origin, res, rng, cfg: ExpertDataConfig) -> np.ndarray | None:
    """A pose close to an obstacle, heading within ±45° of the direction to it."""
    lo, hi = cfg.near_clearance
    xy = sample_free_cell((clear >= lo) & (clear <= hi), origin, res, rng)
    if xy is None:
        return None
    gy, gx = np.gradient(clear)
    r, c = cell_of(xy, origin, res)
    to_obstacle = math.atan2(-gy[r, c], -gx[r, c])  # clearance falls toward the nearest obstacle
    return np.array([xy[0], xy[1], to_obstacle + rng.uniform(-math.pi / 4, math.pi / 4)])


def record_room_expert(seed: int, cfg: ExpertDataConfig = ExpertDataConfig(), split: str = "train",
                       robot: RobotSpec = RobotSpec()) -> dict[str, np.ndarray]:
    """Frames (N, 96, 96, 3) uint8, poses (N, 3), labels (N, horizon, 2) m and trajectory ids (N,)
    (and with ``cfg.alt_goals`` the alternatives' ``alt_labels`` (N, K, horizon, 2) m), driven by
    ``robot`` (its radius inflates the plans, its limits bound the expert; default: the TurtleBot 4
    of ``conf/robot``)."""
    if split != "train":
        raise OdgError(f"training data comes from the train split only, not {split!r}")
    rng = np.random.default_rng(seed)
    layout, pairs = add_clutter(generate_office(seed, split=split), rng, cfg, robot)
    grid = scene_grid(layout)
    clear = inflated_costmap(grid, robot_radius=robot.radius).clearance_m
    res, origin = grid.resolution, grid.origin_xy
    dt = 1.0 / cfg.rate_hz
    frames, poses, labels, tids, alts = [], [], [], [], []
    goal_frames, goal_idx, goal_steps = [], [], []
    nan_label = np.full((cfg.horizon, 2), np.nan)
    tid = seed * 1000
    with World(layout, randomize_colors=rng, onboard=OnboardCameraSpec(), robot=robot) as world:
        world.spawn_robot(1.0, 1.0, 0.0)
        for k in range(cfg.starts_per_room):
            start = None
            if k < len(pairs):  # a clutter route's own start: the clutter lies ahead
                a, b = pairs[k]
                route = _plan(grid, a, b, robot.radius)
                if route is not None and len(route) > 2:
                    start = np.array([a[0], a[1], math.atan2(*(route[2] - route[0])[::-1]) + rng.normal(0, 0.3)])
            if start is None and rng.random() < cfg.near_start_frac:
                start = _near_start(clear, origin, res, rng, cfg)
            if start is None:
                xy = sample_free_cell(clear >= cfg.clearance, origin, res, rng)
                start = np.array([xy[0], xy[1], rng.uniform(-math.pi, math.pi)])
            goals = [pairs[k][1]] if k < len(pairs) else []
            for _ in range(60):
                if len(goals) >= cfg.goals_per_start:
                    break
                g = sample_free_cell(clear >= cfg.clearance, origin, res, rng)
                if g is not None and np.linalg.norm(g - start[:2]) >= cfg.min_goal_dist:
                    goals.append(g)
            for goal in goals:
                path = _plan(grid, start[:2], goal, robot.radius)
                if path is None:
                    continue
                tid += 1
                look = rng.uniform(*cfg.lookahead)
                speed = rng.uniform(*cfg.speed_frac) * robot.max_v
                sigma = rng.uniform(*cfg.noise_w) if rng.random() < cfg.noise_prob else 0.0
                ou = 0.0
                pose = start.copy()
                alt_rng = np.random.default_rng([seed, tid])  # its own stream: v2's draws stay as they were
                alt_paths: list = [None] * cfg.alt_goals
                alt_frame_of: list = [-1] * cfg.alt_goals
                for step_i in range(cfg.max_steps_per_traj):
                    world.set_pose(*pose)
                    frames.append(resize_frame(world.onboard_frame().rgb))
                    poses.append(pose.copy())
                    labels.append(expert_rollout(pose, path, look, speed, robot, dt, cfg.horizon, cfg.substeps))
                    tids.append(tid)
                    if cfg.alt_goals:
                        if step_i % cfg.alt_replan_every == 0:
                            alt_paths = [None if g is None else _plan(grid, pose[:2], g, robot.radius)
                                         for g in sector_goals(pose, clear, origin, res, alt_rng, cfg)]
                            if cfg.alt_goal_frames:
                                alt_frame_of = [_goal_view(world, p, goal_frames) for p in alt_paths]
                        alts.append([nan_label if p is None or len(p) < 2 else
                                     expert_rollout(pose, p, look, speed, robot, dt, cfg.horizon, cfg.substeps)
                                     for p in alt_paths])
                        if cfg.alt_goal_frames:
                            goal_idx.append(alt_frame_of)
                            goal_steps.append([np.nan if p is None else _remaining(pose, p) / (speed * dt)
                                               for p in alt_paths])
                    if np.linalg.norm(path[-1] - pose[:2]) < 0.15:
                        break
                    v, w = expert_command(pose, path, look, speed, robot, dt)
                    ou = 0.7 * ou + sigma * math.sqrt(1 - 0.7 ** 2) * rng.normal()
                    v = float(np.clip(v * (1 + (cfg.noise_v_frac * rng.normal() if sigma else 0.0)), 0.0, robot.max_v))
                    w = float(np.clip(w + ou, -robot.max_w, robot.max_w))
                    nxt = integrate(pose, v, w, dt, cfg.substeps)
                    if clearance_at(clear, nxt[:2], origin, res) < robot.radius + 0.005:
                        break  # the noisy robot would touch something: this trajectory ends here
                    pose = nxt
    n = len(frames)
    out = {
        "frames": np.stack(frames) if n else np.zeros((0, 96, 96, 3), np.uint8),
        "poses": np.asarray(poses, dtype=np.float32).reshape(-1, 3),
        "labels": np.asarray(labels, dtype=np.float32).reshape(-1, cfg.horizon, 2),
        "traj_ids": np.asarray(tids, dtype=np.int64),
    }
    if cfg.alt_goals:
        out["alt_labels"] = np.asarray(alts, dtype=np.float32).reshape(-1, cfg.alt_goals, cfg.horizon, 2)
    if cfg.alt_goals and cfg.alt_goal_frames:
        out["alt_goal_frames"] = np.stack(goal_frames) if goal_frames else np.zeros((0, 96, 96, 3), np.uint8)
        out["alt_goal_idx"] = np.asarray(goal_idx, dtype=np.int64).reshape(-1, cfg.alt_goals)
        out["alt_goal_steps"] = np.asarray(goal_steps, dtype=np.float32).reshape(-1, cfg.alt_goals)
    return out
