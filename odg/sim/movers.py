"""Moving post-map obstacles (beyond the paper): people who walk across the planned route.

Like the post-map obstacles of ``randobs`` they appear after the overhead map is built, so map
and planner never know them; unlike those they move, and they do not yield: each is a kinematic
body (mass 0) whose pose :class:`~odg.sim.world.World` sets before every physics sub-step, so the
robot's contacts with it are detected as with any other body, but the robot cannot push it.

**Placement** (:func:`plan_crossings`, pure numpy + shapely; seeded, see
:func:`crossing_rng`): mover ``k`` of ``count`` crosses the episode's planned route at an
arc-length fraction drawn from the ``k``-th equal share of ``route_fraction``; its walk is
perpendicular to the route there, turned by up to ``angle_jitter_deg``, from
``lateral_distance`` on one side (the side drawn) to ``lateral_distance`` on the other, at a
speed drawn from ``speed_range``. A draw is kept only if the walk, swept by the mover's radius,
keeps clear of walls, furniture and post-map obstacles and of the robot's start and goal. If
none of :data:`TRIES_PER_PASS` draws fits the full walk, a walk that walls or furniture cut short
is accepted, down to :data:`MIN_APPROACH_M` before the route and :func:`exit_distance` past it
(the mover's body just clear of the robot's): every candidate of a grid over the share (21
fractions x 7 angles x 2 sides) is checked and one of those that fit is drawn; failing that, the
same on the ``k``-th share of [0.1, 0.9] of the route (a route that hugs a wall over all of
``route_fraction`` has no room to be crossed there). The speed is drawn last.

**Schedule** (:class:`Mover`): it stands at its start point until the robot's true position
comes within ``trigger_distance`` of the crossing point; it then waits the delay that makes it
reach the crossing point when the robot would, were it to keep its speed (its true speed over
the last :data:`SPEED_WINDOW_S`; the robot's ``max_v`` if it is slower than
:data:`MIN_ROBOT_SPEED`), walks at its speed to the end point and **stops there** (it does not
walk back), so each mover crosses the route once.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass
from typing import Sequence

import numpy as np

from odg.errors import LayoutError
from odg.sim.layout import DynamicObstacles, Layout, Obstacle
from odg.sim.obstacles import point_at_fraction

MIN_APPROACH_M = 0.8  # shortest walk up to the route a crossing may be cut to
EXIT_GAP_M = 0.05  # past the route: the mover's body this far beyond the robot's (see exit_distance)
WIDE_FRACTION = (0.1, 0.9)  # the last pass's route fractions
OBSTACLE_GAP_M = 0.05  # between a mover's body and walls, furniture, post-map obstacles
ENDPOINT_GAP_M = 0.3  # between a mover's body and the robot's body at its start and goal
MIN_CROSSING_SEPARATION_M = 1.0  # between the crossing points of two movers
SPEED_WINDOW_S = 0.5  # the robot's speed is estimated over this much of its recent motion
MIN_ROBOT_SPEED = 0.05  # m/s; a slower robot is timed as if at its max_v
MAX_DELAY_S = 10.0  # longest wait between the trigger and the start of the walk
TRIES_PER_PASS = 100
KIND = "moving_obstacle"


@dataclass(frozen=True)
class Crossing:
    """One mover's seeded walk across the route (world metres, m/s)."""

    index: int
    crossing_xy: tuple[float, float]
    start_xy: tuple[float, float]
    end_xy: tuple[float, float]
    speed: float
    trigger_distance: float
    route_fraction: float
    angle_deg: float  # deviation of the walk from the route's normal
    shape: str = "cylinder"
    radius: float = 0.25
    height: float = 1.7

    @property
    def name(self) -> str:
        return f"moving_{self.index}:person"

    @property
    def length(self) -> float:
        return float(math.hypot(self.end_xy[0] - self.start_xy[0], self.end_xy[1] - self.start_xy[1]))

    @property
    def direction(self) -> np.ndarray:
        d = np.subtract(self.end_xy, self.start_xy)
        return d / max(float(np.linalg.norm(d)), 1e-12)

    @property
    def yaw(self) -> float:
        d = self.direction
        return float(math.atan2(d[1], d[0]))


class Mover:
    """The schedule of one :class:`Crossing`; :meth:`update` is called once per physics sub-step
    with the time at its end and the robot's true position, and returns where the mover is."""

    def __init__(self, crossing: Crossing, robot_max_v: float):
        self.crossing = crossing
        self.robot_max_v = float(robot_max_v)
        self.triggered_t_s: float | None = None
        self.start_t_s: float | None = None
        self.min_clearance_m = math.inf
        self._seen: deque = deque()  # (t, x, y) of the robot over the last SPEED_WINDOW_S

    def robot_speed(self) -> float:
        """The robot's true speed over the last :data:`SPEED_WINDOW_S` it was seen (0 if unseen)."""
        if len(self._seen) < 2:
            return 0.0
        (t0, x0, y0), (t1, x1, y1) = self._seen[0], self._seen[-1]
        return float(math.hypot(x1 - x0, y1 - y0) / (t1 - t0)) if t1 > t0 else 0.0

    def update(self, t_s: float, robot_xy: Sequence[float]) -> np.ndarray:
        c = self.crossing
        if self.triggered_t_s is None:
            self._seen.append((float(t_s), float(robot_xy[0]), float(robot_xy[1])))
            while self._seen[-1][0] - self._seen[0][0] > SPEED_WINDOW_S + 1e-9:
                self._seen.popleft()
            d = math.hypot(robot_xy[0] - c.crossing_xy[0], robot_xy[1] - c.crossing_xy[1])
            if d <= c.trigger_distance:
                v = self.robot_speed()
                v = v if v >= MIN_ROBOT_SPEED else self.robot_max_v
                reach = math.hypot(c.crossing_xy[0] - c.start_xy[0], c.crossing_xy[1] - c.start_xy[1]) / c.speed
                self.triggered_t_s = float(t_s)
                self.start_t_s = float(t_s) + float(np.clip(d / v - reach, 0.0, MAX_DELAY_S))
        return self.position(t_s)

    def position(self, t_s: float) -> np.ndarray:
        """Where the schedule puts the mover at time ``t_s`` (its trigger as seen so far)."""
        c = self.crossing
        walked = 0.0 if self.start_t_s is None else float(np.clip((t_s - self.start_t_s) * c.speed, 0.0, c.length))
        return np.asarray(c.start_xy, dtype=np.float64) + walked * c.direction

    def record(self) -> dict:
        """The crossing, what happened (trigger and walk start times, None if never) and the
        robot's closest approach (footprint to footprint; None if never within the probe)."""
        d = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self.crossing).items()}
        r = lambda v: None if v is None or not math.isfinite(v) else round(float(v), 4)  # noqa: E731
        return {"name": self.crossing.name, "kind": KIND, **d,
                "triggered_t_s": r(self.triggered_t_s), "start_t_s": r(self.start_t_s),
                "min_clearance_m": r(self.min_clearance_m)}


def crossing_rng(spec: DynamicObstacles, path_index: int, episode_seed: int = 0) -> np.random.Generator:
    """The generator of one episode's crossings: from ``(seed, path)``, plus the episode seed
    when ``reseed_per_episode``, so every method meets the same movers on the same episode."""
    key = [int(spec.seed), int(path_index)] + ([int(episode_seed)] if spec.reseed_per_episode else [])
    return np.random.default_rng(np.random.SeedSequence(key))


class _Clearance:
    """Is a disc of radius ``r`` clear of walls and obstacles (shapely, vectorised)?"""

    def __init__(self, room_size: tuple[float, float], obstacles: Sequence[Obstacle], r: float):
        from shapely.geometry import Polygon
        from shapely.ops import unary_union

        self.W, self.D, self.m = float(room_size[0]), float(room_size[1]), float(r) + OBSTACLE_GAP_M
        polys = [Polygon(o.footprint()) for o in obstacles]
        self.union = unary_union(polys) if polys else None

    def free(self, xy: np.ndarray) -> np.ndarray:
        """(N,) bool for points ``xy`` (N, 2)."""
        import shapely

        xy = np.atleast_2d(xy)
        m = self.m
        ok = (xy[:, 0] >= m) & (xy[:, 0] <= self.W - m) & (xy[:, 1] >= m) & (xy[:, 1] <= self.D - m)
        if self.union is not None and ok.any():
            ok[ok] = shapely.distance(self.union, shapely.points(xy[ok])) >= m
        return ok

    def extent(self, c: np.ndarray, d: np.ndarray, limit: float, step: float = 0.05) -> float:
        """How far from ``c`` along unit ``d`` (up to ``limit``) the disc stays clear."""
        r = np.append(np.arange(1, int(math.floor(limit / step + 1e-9)) + 1) * step, limit)
        bad = np.flatnonzero(~self.free(c + r[:, None] * d))
        return float(limit) if not bad.size else (float(r[bad[0] - 1]) if bad[0] else 0.0)


def _segment_point_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(a + t * ab - p))


def exit_distance(radius: float, robot_radius: float) -> float:
    """Shortest walk past the route a crossing may be cut to: the mover's body clear of the body
    of a robot on the route."""
    return radius + robot_radius + EXIT_GAP_M


def _walk_direction(tan: np.ndarray, angle_deg: float, side: float) -> np.ndarray:
    a = math.radians(angle_deg)
    n = np.array([-tan[1], tan[0]])
    return side * np.array([math.cos(a) * n[0] - math.sin(a) * n[1], math.sin(a) * n[0] + math.cos(a) * n[1]])


def plan_crossings(
    spec: DynamicObstacles,
    route: np.ndarray,
    room_size: tuple[float, float],
    obstacles: Sequence[Obstacle],
    endpoints: Sequence[Sequence[float]],
    rng: np.random.Generator,
    robot_radius: float = 0.17,
    source: str = "<layout>",
) -> list[Crossing]:
    """The crossings of ``spec`` over ``route`` (the episode's planned path, (N, 2)); see the
    module docstring. ``obstacles``: furniture and post-map obstacles; ``endpoints``: the
    robot's start and goal. Raises :class:`LayoutError` when a mover cannot be placed."""
    if spec.count == 0:
        return []
    route = np.asarray(route, dtype=np.float64).reshape(-1, 2)
    if len(route) < 2:
        raise LayoutError(f"{source}: dynamic_obstacles: the planned route has no length to cross")
    clear = _Clearance(room_size, obstacles, spec.radius)
    ends = [np.asarray(e, dtype=np.float64)[:2] for e in endpoints]
    L = spec.lateral_distance
    exit_min = min(L, exit_distance(spec.radius, robot_radius))
    approach_min = min(L, MIN_APPROACH_M)
    out: list[Crossing] = []

    def walk(k, u, angle, side, need_in, need_out):
        """The crossing for one draw, or None if it does not fit."""
        c, tan = point_at_fraction(route, u, tangent_window_m=0.3)
        d = _walk_direction(tan, angle, side)
        if not clear.free(c)[0]:
            return None
        back, fwd = clear.extent(c, -d, L), clear.extent(c, d, L)
        if back < need_in - 1e-9 or fwd < need_out - 1e-9:
            return None
        s, e = c - back * d, c + fwd * d
        if any(_segment_point_distance(s, e, p) < spec.radius + robot_radius + ENDPOINT_GAP_M for p in ends):
            return None
        if any(math.hypot(*(c - np.asarray(o.crossing_xy))) < MIN_CROSSING_SEPARATION_M for o in out):
            return None
        return (k, (float(c[0]), float(c[1])), (float(s[0]), float(s[1])), (float(e[0]), float(e[1])), u, angle)

    for k in range(spec.count):
        found = None
        lo, hi = spec.route_fraction
        share = (hi - lo) / spec.count
        for _ in range(TRIES_PER_PASS):  # a full walk, drawn
            u = float(rng.uniform(lo + k * share, lo + (k + 1) * share))
            angle = float(rng.uniform(-spec.angle_jitter_deg, spec.angle_jitter_deg))
            side = 1.0 if rng.random() < 0.5 else -1.0
            found = walk(k, u, angle, side, L, L)
            if found:
                break
        for lo, hi in ((spec.route_fraction, WIDE_FRACTION) if found is None else ()):
            # a walk cut short by walls or furniture: every candidate of a grid, one drawn
            share = (hi - lo) / spec.count
            us = np.linspace(lo + k * share, lo + (k + 1) * share, 21)
            angles = np.linspace(-spec.angle_jitter_deg, spec.angle_jitter_deg, 7)
            cands = [w for u in us for a in angles for sd in (1.0, -1.0)
                     if (w := walk(k, float(u), float(a), sd, approach_min, exit_min))]
            if cands:
                found = cands[int(rng.integers(len(cands)))]
                break
        if found is None:
            raise LayoutError(f"{source}: dynamic_obstacles: could not place mover {k + 1} of {spec.count} across "
                              "the planned route clear of walls, furniture and the start and goal; lower count or "
                              "lateral_distance, or widen route_fraction")
        speed = float(rng.uniform(*spec.speed_range))
        out.append(Crossing(*found[:4], speed, float(spec.trigger_distance), *found[4:],
                            spec.shape, float(spec.radius), float(spec.height)))
    return out


def episode_crossings(layout: Layout, path_index: int, route: np.ndarray, post_map: Sequence[Obstacle],
                      episode_seed: int = 0, robot_radius: float = 0.17) -> list[Crossing]:
    """:func:`plan_crossings` for one episode of ``layout`` (nothing when ``count`` is 0)."""
    spec = layout.dynamic_obstacles
    if spec.count == 0:
        return []
    p = layout.path(path_index)
    return plan_crossings(spec, route, layout.room.size, list(layout.furniture) + list(post_map),
                          [p.start[:2], p.goal], crossing_rng(spec, path_index, episode_seed),
                          robot_radius=robot_radius, source=layout.source)
