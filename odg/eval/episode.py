"""One episode of docs/architecture.md §1: map once, plan, segment, then the 4 Hz control loop.

:func:`prepare_scene` builds the world, captures the overhead depth (before any post-map
obstacle exists), maps, plans every path of the layout, places the post-map obstacles on the
planned routes and computes the true shortest path ℓ. :func:`run_episode` drives the robot until
it is within ``stop_radius`` of the goal (by its own odometry) or the time budget runs out; the
same rule holds for every method. The method is one object of typed stages
(:class:`~odg.eval.method.Method`: perception, selector, replanner, controller), each called once
per cycle; everything between is a plain call on arrays. A replanner (``odg.planning.replan``,
beyond the paper) may replace the path during the loop; the paper's
:class:`~odg.planning.replan.NoReplanner` never does.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from dataclasses import dataclass, field, replace
from functools import partial
from typing import Callable

import numpy as np

from odg.errors import OdgError, PlanningError
from odg.mapping.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from odg.mapping.overhead import overhead_occupancy
from odg.planning.global_planner import inflated_costmap, plan_path, shortest_path_length
from odg.planning.replan import ReplanEvent
from odg.planning.segment import Segmentation, segment_path
from odg.planning.waypoints import ActiveWaypointTracker, body_direction, body_xy
from odg.control.controller import ControlInputs
from odg.eval.capture import StepObservation
from odg.eval.contacts import ContactEvent, ContactLog
from odg.eval.method import Method
from odg.eval.metrics import EpisodeMetrics, compute_metrics
from odg.eval.timing import StageClock
from odg.sim.groundtruth import scene_grid
from odg.sim.layout import Layout, Obstacle
from odg.sim.movers import episode_crossings
from odg.sim.obstacles import place_random_obstacles
from odg.sim.odometry import Odometry, OdometryNoise
from odg.sensors.model import SensorEpisode, Sensors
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
    end_on_collision: bool = False  # True (episode=barn, the BARN rules): the first contact onset ends the run

    def __post_init__(self):
        if not self.rate_hz > 0:
            raise OdgError(f"episode.rate_hz must be > 0, got {self.rate_hz}")
        if self.time_budget_s is not None and not self.time_budget_s > 0:
            raise OdgError(f"episode.time_budget_s must be > 0 (or null for the default), got {self.time_budget_s}")

    def budget_s(self, shortest_path_m: float, max_v: float) -> float:
        """The episode's time budget: ``time_budget_s``, or the default rule above."""
        if self.time_budget_s is not None:
            return self.time_budget_s
        return self.budget_factor * shortest_path_m / max_v + self.budget_offset_s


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
    planned: list[np.ndarray]  # dense planned path of every layout path, on the map of ideal sensors (what lays out the world)
    segmentation: Segmentation  # of this episode's path
    post_map: list[Obstacle]
    true_free: np.ndarray  # cells the robot centre may occupy on the true scene
    true_grid: OccupancyGrid
    shortest_path_m: float
    timings: dict
    planner: Callable  # what made ``planned`` / ``segmentation`` with the robot's radius bound (a replanner reuses it)
    segmenter: Callable
    sensors: SensorEpisode = field(default_factory=lambda: Sensors().episode(0))  # how the sensors err (ideal: not at all)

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
    frames = capture_overhead(world)
    return frames, map_frames(frames, world.layout, mapper)


def capture_overhead(world: World) -> list[DepthFrame]:
    """Every overhead camera's frame, as the simulator renders it (ideal sensors)."""
    return [world.capture_overhead(i) for i in range(len(world.layout.overhead_cameras))]


def map_frames(frames: list[DepthFrame], layout: Layout, mapper: Callable = overhead_occupancy) -> OccupancyGrid:
    """The overhead frames' grids over the room (+ walls), fused (§3.1)."""
    room = layout.room
    t = room.wall_thickness
    bounds = (-t, -t, room.size[0] + t, room.size[1] + t)
    return _fuse([mapper(f.depth, f.intrinsics, f.calibration, bounds=bounds) for f in frames])


def prepare_scene(
    layout: Layout,
    path_index: int,
    planner: Callable | None = None,
    segmenter: Callable = segment_path,
    mapper: Callable = overhead_occupancy,
    robot: RobotSpec = RobotSpec(),
    camera: OnboardCameraSpec = OnboardCameraSpec(),
    physics_hz: float = 60.0,
    episode_seed: int = 0,
    sensors: Sensors = Sensors(),
) -> Scene:
    """World, overhead map, plans, segmentation, post-map obstacles and ℓ for one episode.
    With ``post_map_obstacles.reseed_per_episode`` the random obstacles are drawn from
    ``(random.seed, episode_seed)`` instead of ``random.seed`` alone. ``planner`` (default: the
    grid planner for ``robot``'s radius) takes ``(grid, start_xy, goal_xy)``. ``sensors`` (default
    ideal) is bound to ``episode_seed`` and kept in the scene for the loop."""
    layout.path(path_index)  # validates the index
    planner = partial(plan_path, robot_radius=robot.radius) if planner is None else planner
    layout = reseeded(layout, episode_seed)
    tm = {}
    t0 = time.perf_counter()
    world = World(layout, robot=robot, onboard=camera, physics_hz=physics_hz)
    try:
        t1 = time.perf_counter()
        sens = sensors.episode(int(episode_seed))
        raw = capture_overhead(world)
        frames = raw if sens.ideal else [sens.overhead_frame(f) for f in raw]
        grid = map_frames(frames, layout, mapper)
        # The world (post-map obstacles on the planned routes, movers crossing them) is laid out
        # from the plans on the map of ideal sensors, so that sensor error changes what the robot
        # perceives, never the scene it is in; the robot follows its plan on the sensed map.
        world_grid = grid if sens.ideal else map_frames(raw, layout, mapper)
        tm["mapping_s"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        planned = []
        for k, p in enumerate(layout.paths, start=1):
            try:
                planned.append(planner(world_grid, p.start[:2], p.goal).points)
            except PlanningError as e:
                if k == path_index or layout.post_map_obstacles.random.count:
                    raise PlanningError(f"{layout.source}: path {k}: {e}") from None
                planned.append(np.array([p.start[:2], p.goal]))  # other paths only seed obstacles
        own = planned[path_index - 1]
        if not sens.ideal:
            p = layout.path(path_index)
            try:
                # The true scene has shown the start free (above) and the robot stands on it: a
                # sensed cell that puts it inside its margin is sensor error (Nav2's footprint
                # clearing). A map on which the start is clear plans as before, cell for cell.
                own = planner(grid, p.start[:2], p.goal, clear_footprint=True).points
            except PlanningError as e:
                raise PlanningError(f"{layout.source}: path {path_index} on the sensed map: {e}") from None
        tm["planning_s"] = time.perf_counter() - t1
        seg = segmenter(own)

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
        return Scene(layout, path_index, world, frames, grid, planned, seg, post, free, tg, ell, tm, planner, segmenter,
                     sens)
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


def unplanned_result(scene: Scene, settings: EpisodeSettings = EpisodeSettings()) -> EpisodeResult:
    """The episode of a robot that got no path (its sensed map had none): it stays at the start.
    ``scene`` is the scene on the true map, for ℓ and the budget."""
    budget = settings.budget_s(scene.shortest_path_m, scene.world.robot_spec.max_v)
    start = scene.start[None, :]
    metrics = compute_metrics(start[:, :2], scene.goal, 0, scene.shortest_path_m, settings.success_radius)
    return EpisodeResult(metrics, start.copy(), start.copy(), 0, 0.0, 0.0, budget, False, 0, {}, {})


def ignore_step(observation: StepObservation) -> None:
    """The default observer: the loop shows its cycles to no one."""


def run_episode(
    scene: Scene,
    method: Method,
    settings: EpisodeSettings = EpisodeSettings(),
    seed: int = 0,
    observer: Callable[[StepObservation], None] = ignore_step,
) -> EpisodeResult:
    """The 4 Hz control loop of docs/architecture.md §1 on a prepared scene, one line per stage of
    ``method`` (:class:`~odg.eval.method.Method`): perception (onboard depth -> BEV), selector
    (d̂ -> d̂_trav, Eq. 7), replanner (may replace the path from the next cycle on), controller
    ((v, w) from the guided policy, Eq. 2-6 + execution + PD, or a local planner), physics.
    ``observer`` gets a :class:`~odg.eval.capture.StepObservation` per cycle (video, Rerun)."""
    world = scene.world
    dt = 1.0 / settings.rate_hz
    budget = settings.budget_s(scene.shortest_path_m, world.robot_spec.max_v)
    max_steps = max(1, int(math.ceil(budget * settings.rate_hz - 1e-9)))
    start, goal = scene.start, scene.goal
    world.spawn_robot(*start)
    odo = Odometry(start, settings.odometry_noise, seed=seed)
    sensors = scene.sensors
    hold_s = 0.0 if sensors.actuation is None else sensors.actuation.latency_periods * dt
    last_cmd = (0.0, 0.0)  # what the wheels run until a late command arrives
    tracker = ActiveWaypointTracker(scene.segmentation.points, scene.segmentation.breakpoints)
    perception, selector, controller, replanner = method.perception, method.selector, method.controller, method.replanner
    localizer = method.localizer
    controller.reset(int(seed))
    selector.reset()
    perception.reset(odo.pose, scene.grid)
    replanner.reset(scene.grid, scene.segmentation, goal, scene.planner, scene.segmenter)
    localizer.reset(odo.pose, scene.grid)

    traj, odom = [world.true_pose()], [odo.pose.copy()]
    clock, log = StageClock(), defaultdict(list)
    contacts = ContactLog(world.bodies, world.physics_dt, world.post_map_positions())
    clearance = np.full(len(world.post_map_groups), np.inf)  # closest approach per post-map obstacle
    collisions, in_contact, fallbacks = 0, False, 0
    stopped = False
    wall0 = time.perf_counter()
    steps = 0
    for steps in range(1, max_steps + 1):
        pose, t = odo.pose, (steps - 1) * dt  # odometry pose (known start + relative tracking, §3.3.1)
        with clock("render"):  # the simulator draws the camera's frame (on a robot the camera delivers it)
            frame = sensors.onboard_frame(world.onboard_frame())
        if localizer.active:  # beyond the paper: the pose matched against M (odg/mapping/map_localization.py)
            with clock("localize"):
                fixed = localizer.correct(frame.depth, pose, t)
            log["localized"].append(None if fixed is None else list(localizer.events[-1].delta))  # rounded to 0.1 mm
            if fixed is not None:
                odo.pose = fixed
                pose = odo.pose
        with clock("waypoint"):
            active, _ = tracker.update(pose[:2])  # active intermediate waypoint of the path
            d_hat = body_direction(pose, active)  # desired unit direction d̂ (body frame)
        with clock("bev_select"):
            grid = perception.update(frame.depth, pose, t)  # BEV traversability map (None: read by no stage)
            sel = selector.select(grid, d_hat, waypoint=body_xy(pose, active))  # d̂_trav (Eq. 7)
        fallbacks += int(sel.fallback)
        with clock("replan"):  # a new path is followed from the next cycle on
            new = replanner.observe(pose, grid, sel.fallback, t)
        if new is not None:
            tracker = ActiveWaypointTracker(new.points, new.breakpoints)
        cmd = controller.act(ControlInputs(pose, active, d_hat, sel, frame.rgb, grid, dt, (*last_cmd, hold_s)), clock)
        for key, value in cmd.log.items():
            log[key].append(value)
        with clock("physics"):
            if sensors.ideal:
                res = world.step(cmd.v, cmd.w, dt)
                odo.integrate(res.increments)
            else:  # the drive errs (latency, wheel-speed error) and the encoders do not see it
                fv, fw = sensors.drive()
                res = world.step(cmd.v * fv, cmd.w * fw, dt,
                                 hold=(last_cmd[0] * fv, last_cmd[1] * fw, hold_s) if hold_s > 0 else None)
                odo.integrate(sensors.encoders(res.increments, (fv, fw)))
                last_cmd = (cmd.v, cmd.w)
        touching = bool(res.touched)
        collisions += int(touching and not in_contact)  # the paper's collision: any contact onset
        in_contact = touching
        contacts.update(steps, t, res.contacts, res.contact_time_s, world.post_map_positions())
        clearance = np.minimum(clearance, res.post_map_clearance_m) if clearance.size else clearance
        traj.append(world.true_pose())
        odom.append(odo.pose.copy())
        log["d_hat"].append(d_hat.tolist())
        log["direction"].append(np.asarray(sel.direction).tolist())
        log["phi_deg"].append(None if sel.passthrough else float(sel.phi_deg))
        log["fallback"].append(bool(sel.fallback))
        if grid is not None and grid.movers_xy is not None:  # a perception that tracks movers
            log["movers"].append(np.round(grid.movers_xy, 3).tolist())
        log["sample"].append(cmd.sample)
        log["waypoint"].append(cmd.waypoint.tolist())
        log["cmd"].append([cmd.v, cmd.w])
        log["clearance_m"].append(float(res.post_map_clearance_m.min()) if res.post_map_clearance_m.size else None)
        mxy, mr = world.mover_discs(t)  # where the movers were at the frame
        observer(StepObservation(steps, t, traj[-2], odom[-2], frame, grid, d_hat,
                                 None if sel.passthrough else sel, sel.direction, cmd.positions_m, cmd.sample,
                                 cmd.waypoint, (cmd.v, cmd.w), active, tracker.points, mxy, mr))
        if np.hypot(*(odo.pose[:2] - goal)) <= settings.stop_radius:
            stopped = True
            break
        if settings.end_on_collision and collisions:  # the BARN rules: a collision ends the run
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
