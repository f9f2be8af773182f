"""One episode of DESIGN §1: map once, plan, segment, then the 4 Hz guided control loop.

:func:`prepare_scene` builds the world, captures the overhead depth (before any post-map
obstacle exists), maps, plans every path of the layout, places the post-map obstacles on the
planned routes and computes the true shortest path ℓ. :func:`run_episode` drives the robot until
it is within ``stop_radius`` of the goal (by its own odometry) or the time budget runs out; the
same rule holds for every method. Everything between is a plain call on arrays. A replanner
(``odg.planning.replan``, beyond the paper) may replace the path during the loop; the default
:class:`~odg.planning.replan.NoReplanner` is never called, so the paper's loop is unchanged.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np
import torch

from odg.control.execution import Execution
from odg.control.pd import pd_control
from odg.errors import OdgError, PlanningError
from odg.guidance.base import CostGuidance, GuidanceTarget
from odg.mapping.bev import traversability_bev
from odg.mapping.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from odg.mapping.overhead import overhead_occupancy
from odg.planning.global_planner import inflated_costmap, plan_path, shortest_path_length
from odg.planning.replan import NoReplanner, ReplanEvent
from odg.planning.segment import Segmentation, segment_path
from odg.planning.waypoints import ActiveWaypointTracker, body_direction, body_xy
from odg.policy.runtime import PolicyRunner
from odg.eval.capture import StepObservation
from odg.eval.contacts import ContactEvent, ContactLog
from odg.eval.metrics import EpisodeMetrics, compute_metrics
from odg.eval.timing import StageClock
from odg.sim.groundtruth import scene_grid
from odg.sim.layout import Layout, Obstacle
from odg.sim.movers import episode_crossings
from odg.sim.obstacles import place_random_obstacles
from odg.sim.odometry import Odometry, OdometryNoise
from odg.sim.world import DepthFrame, OnboardCameraSpec, RobotSpec, World


@dataclass(frozen=True)
class EpisodeSettings:
    """Episode rules. The default time budget is ``budget_factor * ℓ / max_v + budget_offset_s``:
    ℓ / max_v is the time a robot at full speed needs on the shortest path; the factor 2 and
    10 s allow for turning on the spot and for detours around unmapped obstacles."""

    rate_hz: float = 4.0
    stop_radius: float = 0.2
    success_radius: float = 0.5
    time_budget_s: float | None = None
    budget_factor: float = 2.0
    budget_offset_s: float = 10.0
    waypoint_index: int = 2  # NoMaD deployment: waypoint 2 of the chosen sample
    physics_hz: float = 60.0
    odometry_noise: OdometryNoise = OdometryNoise()

    def __post_init__(self):
        if not self.rate_hz > 0:
            raise OdgError(f"episode.rate_hz must be > 0, got {self.rate_hz}")
        if self.time_budget_s is not None and not self.time_budget_s > 0:
            raise OdgError(f"episode.time_budget_s must be > 0 (or null for the default), got {self.time_budget_s}")


def _fuse(grids: list[OccupancyGrid]) -> OccupancyGrid:
    """Grids on one raster fused: occupied wins, any observer's free fills unknown."""
    g = grids[0].grid.copy()
    for other in grids[1:]:
        o = other.grid
        g = np.where((g == OCCUPIED) | (o == OCCUPIED), OCCUPIED, np.where(g == UNKNOWN, o, g)).astype(np.int8)
    return OccupancyGrid(g, grids[0].origin_xy, grids[0].resolution)


@dataclass
class Scene:
    layout: Layout
    path_index: int
    world: World
    overhead: list[DepthFrame]
    grid: OccupancyGrid
    planned: list[np.ndarray]  # dense planned path of every layout path
    segmentation: Segmentation  # of this episode's path
    post_map: list[Obstacle]
    true_free: np.ndarray  # cells the robot centre may occupy on the true scene
    true_grid: OccupancyGrid
    shortest_path_m: float
    timings: dict = field(default_factory=dict)
    planner: Callable = plan_path  # what made ``planned`` / ``segmentation`` (a replanner reuses them)
    segmenter: Callable = segment_path

    @property
    def start(self) -> np.ndarray:
        s = self.layout.path(self.path_index).start
        return np.array([s[0], s[1], math.radians(s[2])])

    @property
    def goal(self) -> np.ndarray:
        return np.asarray(self.layout.path(self.path_index).goal, dtype=np.float64)


def reseeded(layout: Layout, episode_seed: int) -> Layout:
    """``layout`` whose random post-map obstacles are seeded by the episode too, if it asks for it."""
    pm = layout.post_map_obstacles
    if not pm.reseed_per_episode or pm.random.count == 0:
        return layout
    seed = int(np.random.SeedSequence([int(pm.random.seed), int(episode_seed)]).generate_state(1)[0])
    return replace(layout, post_map_obstacles=replace(pm, random=replace(pm.random, seed=seed)))


def build_map(world: World, mapper: Callable = overhead_occupancy) -> tuple[list[DepthFrame], OccupancyGrid]:
    """Capture every overhead camera once and fuse their grids over the room (+ walls)."""
    room = world.layout.room
    t = room.wall_thickness
    bounds = (-t, -t, room.size[0] + t, room.size[1] + t)
    frames = [world.capture_overhead(i) for i in range(len(world.layout.overhead_cameras))]
    grids = [mapper(f.depth, f.intrinsics, f.calibration, bounds=bounds) for f in frames]
    return frames, _fuse(grids)


def prepare_scene(
    layout: Layout,
    path_index: int,
    planner: Callable = plan_path,
    segmenter: Callable = segment_path,
    mapper: Callable = overhead_occupancy,
    robot: RobotSpec = RobotSpec(),
    camera: OnboardCameraSpec = OnboardCameraSpec(),
    physics_hz: float = 60.0,
    episode_seed: int = 0,
) -> Scene:
    """World, overhead map, plans, segmentation, post-map obstacles and ℓ for one episode.
    With ``post_map_obstacles.reseed_per_episode`` the random obstacles are drawn from
    ``(random.seed, episode_seed)`` instead of ``random.seed`` alone."""
    layout.path(path_index)  # validates the index
    layout = reseeded(layout, episode_seed)
    tm = {}
    t0 = time.perf_counter()
    world = World(layout, robot=robot, onboard=camera, physics_hz=physics_hz)
    try:
        t1 = time.perf_counter()
        frames, grid = build_map(world, mapper)
        tm["mapping_s"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        planned = []
        for k, p in enumerate(layout.paths, start=1):
            try:
                planned.append(planner(grid, p.start[:2], p.goal).points)
            except PlanningError as e:
                if k == path_index or layout.post_map_obstacles.random.count:
                    raise PlanningError(f"{layout.source}: path {k}: {e}") from None
                planned.append(np.array([p.start[:2], p.goal]))  # other paths only seed obstacles
        tm["planning_s"] = time.perf_counter() - t1
        seg = segmenter(planned[path_index - 1])

        def true_free_of(extra) -> tuple[np.ndarray, OccupancyGrid]:
            tg = scene_grid(layout, extra)
            cm = inflated_costmap(tg, robot_radius=robot.radius, unknown_is_lethal=True)
            return cm.clearance_m >= robot.radius, tg

        def all_reachable(extra) -> bool:
            free, tg = true_free_of(extra)
            try:
                for p in layout.paths:
                    shortest_path_length(free, tg.resolution, tg.origin_xy, p.start[:2], p.goal)
            except PlanningError:
                return False
            return True

        post = list(layout.post_map_obstacles.fixed) + place_random_obstacles(layout, planned, all_reachable)
        world.add_post_map_obstacles(post, mass=layout.post_map_obstacles.mass)
        free, tg = true_free_of(post)
        world.add_movers(episode_crossings(layout, path_index, planned[path_index - 1], post, episode_seed, robot.radius))
        p = layout.path(path_index)
        try:
            ell = shortest_path_length(free, tg.resolution, tg.origin_xy, p.start[:2], p.goal)
        except PlanningError as e:
            raise PlanningError(f"{layout.source}: path {path_index} on the true scene: {e}") from None
        tm["scene_s"] = time.perf_counter() - t0
        return Scene(layout, path_index, world, frames, grid, planned, seg, post, free, tg, ell, tm,
                     planner=planner, segmenter=segmenter)
    except BaseException:
        world.close()
        raise


@dataclass
class EpisodeResult:
    metrics: EpisodeMetrics
    trajectory: np.ndarray  # (N, 3) true poses at the policy rate, start included
    odometry: np.ndarray  # (N, 3) odometry poses
    steps: int
    sim_time_s: float
    wall_time_s: float
    time_budget_s: float
    stopped: bool  # reached the stop radius (by odometry) before the budget ran out
    selector_fallbacks: int
    stage_ms: dict  # median per-stage latency over the control cycles
    log: dict  # per-step diagnostics (desired and selected directions, chosen waypoints)
    replans: list[ReplanEvent] = field(default_factory=list)  # every replanning attempt, in order
    onboard_obstacles_xy: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # marked by the replanner
    contacts: list[ContactEvent] = field(default_factory=list)  # every contact event, in order
    contact_time_s: float = 0.0  # time in contact with anything but the floor
    post_map_clearance_m: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (K,) closest approach
    post_map_displacement_m: np.ndarray = field(default_factory=lambda: np.zeros(0))  # (K,) pushed by, at the end
    moving: list[dict] = field(default_factory=list)  # each moving obstacle's crossing and closest approach

    @property
    def num_replans(self) -> int:
        """Successful replans (the path was replaced)."""
        return sum(1 for e in self.replans if e.ok)


def _target(pose: np.ndarray, active: np.ndarray, direction: np.ndarray, metres_per_unit: float) -> GuidanceTarget:
    """What the guidance steers toward: the (selected) direction and the active waypoint, both in
    the body frame (x forward, y left)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rel = active - pose[:2]
    return GuidanceTarget(direction=np.asarray(direction, dtype=np.float64),
                          waypoint=np.array([c * rel[0] + s * rel[1], -s * rel[0] + c * rel[1]]),
                          metres_per_unit=metres_per_unit)


def run_episode(
    scene: Scene,
    policy: PolicyRunner,
    guidance: CostGuidance,
    selector,
    settings: EpisodeSettings = EpisodeSettings(),
    seed: int = 0,
    bev: Callable = traversability_bev,
    replanner=None,
    execution: Execution = Execution(),
    memory=None,
    observer=None,
    local_planner=None,
) -> EpisodeResult:
    """The 4 Hz control loop of DESIGN §1 on a prepared scene. ``replanner`` (default
    :class:`~odg.planning.replan.NoReplanner`: plan once, as the paper) may replace the path;
    ``execution`` turns the samples and d̂_trav into the controller's waypoint (default: NoMaD's
    sample 0); ``memory`` (default None: the paper's per-frame BEV) adds past frames registered
    by odometry (:class:`~odg.mapping.obstacle_memory.ObstacleMemory`). ``observer`` (default None:
    not called) gets a :class:`~odg.eval.capture.StepObservation` per cycle (video, Rerun).
    ``local_planner`` (default None: the policy drives) replaces policy, guidance and PD with a
    classical planner's ``plan(pose, active, d_hat, bev, dt)`` (:mod:`odg.control.mppi`)."""
    world = scene.world
    robot = world.robot_spec
    dt = 1.0 / settings.rate_hz
    budget = settings.time_budget_s
    if budget is None:
        budget = settings.budget_factor * scene.shortest_path_m / robot.max_v + settings.budget_offset_s
    max_steps = max(1, int(math.ceil(budget * settings.rate_hz - 1e-9)))
    start, goal = scene.start, scene.goal
    world.spawn_robot(*start)
    odo = Odometry(start, settings.odometry_noise, seed=seed)
    tracker = ActiveWaypointTracker(scene.segmentation.points, scene.segmentation.breakpoints)
    gen = torch.Generator().manual_seed(int(seed))
    if local_planner is None:
        policy.reset()
    else:  # a classical local planner drives instead of the policy (beyond the paper)
        local_planner.reset(int(seed))
    if hasattr(selector, "reset"):  # a stateful selector starts each episode afresh
        selector.reset()
    if memory is not None:
        memory.reset(odo.pose)
    replanner = NoReplanner() if replanner is None else replanner
    replanner.reset(scene.grid, scene.segmentation, goal, scene.planner, scene.segmenter)
    replanning = bool(getattr(replanner, "active", True))  # NoReplanner: not called at all
    needs_bev = getattr(selector, "needs_bev", True)  # a pass-through selector needs no BEV
    uses_waypoint = getattr(selector, "uses_waypoint", False)  # odg/selection/geodesic.py
    make_bev = needs_bev or local_planner is not None or (replanning and getattr(replanner, "needs_bev", True))
    guided = guidance.active

    traj, odom = [world.true_pose()], [odo.pose.copy()]
    clock, log = StageClock(), defaultdict(list)
    contacts = ContactLog(world.bodies, world.physics_dt, world.post_map_positions())
    clearance = np.full(len(world.post_map_groups), np.inf)  # closest approach per post-map obstacle
    collisions, in_contact, fallbacks = 0, False, 0
    stopped = False
    wall0 = time.perf_counter()
    steps = 0
    for steps in range(1, max_steps + 1):
        pose = odo.pose  # odometry pose (known start + relative tracking, §3.3.1)
        with clock("render"):
            active, _ = tracker.update(pose[:2])  # active intermediate waypoint of the path
            d_hat = body_direction(pose, active)  # desired unit direction d̂ (body frame)
            frame = world.onboard_frame()
        with clock("bev_select"):
            grid = bev(frame.depth.depth, frame.depth.intrinsics, frame.depth.calibration,
                       robot_radius=robot.radius) if make_bev else None  # BEV traversability map
            if memory is not None and grid is not None:  # + past frames by odometry (beyond the paper)
                grid = memory.update(grid, pose, (steps - 1) * dt, robot.radius)
            if not needs_bev:
                sel = None
            elif uses_waypoint:  # a selector that scores headings by the distance to the waypoint
                sel = selector.select(grid, d_hat, waypoint=body_xy(pose, active))
            else:
                sel = selector.select(grid, d_hat)  # d̂_trav (Eq. 7)
        direction = d_hat if sel is None else sel.direction
        fallback = bool(sel is not None and sel.fallback)
        fallbacks += int(fallback)
        if replanning:  # the new path is followed from the next cycle on
            with clock("replan"):
                new = replanner.observe(pose, grid, fallback, (steps - 1) * dt)
            if new is not None:
                tracker = ActiveWaypointTracker(new.points, new.breakpoints)
        if local_planner is not None:  # (v, w) from the planner on the BEV; out.positions_m[0] is its plan
            with clock("local_plan"):
                out = local_planner.plan(pose, active, d_hat, grid, dt)
            v, w, k = out.v, out.w, 0
            wp = out.plan_xy[min(settings.waypoint_index, len(out.plan_xy) - 1)]
            log["rollouts"].append(np.round(out.positions_m, 2).tolist())
        else:
            with clock("encode"):
                policy.observe(frame.rgb)  # context of frames, goal masked
            with clock("sample"):
                target = _target(pose, active, direction, policy.metres_per_unit)
                out = policy.act(gen, guidance.bind(target) if guided else None, guidance.guide_steps)  # Eq. 2-6
            with clock("control"):
                deviated = sel is not None and (sel.fallback or sel.phi_deg != 0.0)
                k, wp, turn = execution.waypoint(out.positions_m, target.direction, deviated, settings.waypoint_index)
                v, w = pd_control(wp, dt=dt, max_v=robot.max_v, max_w=robot.max_w)
                if turn:
                    v, w = 0.0, math.copysign(robot.max_w, wp[1])
        with clock("physics"):
            res = world.step(v, w, dt)
        odo.integrate(res.increments)
        touching = bool(res.touched)
        collisions += int(touching and not in_contact)  # the paper's collision: any contact onset
        in_contact = touching
        contacts.update(steps, (steps - 1) * dt, res.contacts, res.contact_time_s, world.post_map_positions())
        clearance = np.minimum(clearance, res.post_map_clearance_m) if clearance.size else clearance
        traj.append(world.true_pose())
        odom.append(odo.pose.copy())
        log["d_hat"].append(d_hat.tolist())
        log["direction"].append(np.asarray(direction).tolist())
        log["phi_deg"].append(None if sel is None else float(sel.phi_deg))
        log["fallback"].append(bool(fallback))
        log["sample"].append(int(k))
        log["waypoint"].append(wp.tolist())
        log["cmd"].append([v, w])
        log["clearance_m"].append(float(res.post_map_clearance_m.min()) if res.post_map_clearance_m.size else None)
        if observer is not None:  # video / Rerun capture (odg/eval/capture.py)
            mxy, mr = world.mover_discs((steps - 1) * dt)  # where the movers were at the frame
            observer(StepObservation(steps, (steps - 1) * dt, traj[-2], odom[-2], frame, grid, d_hat, sel, direction,
                                     out.positions_m, int(k), wp, (v, w), active, tracker.points, mxy, mr))
        if np.hypot(*(odo.pose[:2] - goal)) <= settings.stop_radius:
            stopped = True
            break
    wall = time.perf_counter() - wall0
    traj_a, odom_a = np.asarray(traj), np.asarray(odom)
    metrics = compute_metrics(traj_a[:, :2], goal, collisions, scene.shortest_path_m, settings.success_radius)
    stage_ms = clock.medians_ms()
    events = contacts.finish()
    displacement = (np.hypot(*(world.post_map_positions() - contacts.start_xy).T) if world.post_map_groups
                    else np.zeros(0))
    return EpisodeResult(metrics, traj_a, odom_a, steps, steps * dt, wall, budget, stopped, fallbacks, stage_ms,
                         dict(log), replans=list(replanner.events),
                         onboard_obstacles_xy=replanner.onboard_obstacles_xy(), contacts=events,
                         contact_time_s=contacts.contact_time_s, post_map_clearance_m=clearance,
                         post_map_displacement_m=np.atleast_1d(displacement), moving=world.mover_records())
