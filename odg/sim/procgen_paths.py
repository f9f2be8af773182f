"""Procedural benchmark environments: a generated office with the paper's three kinds of path.

``procgen_layout(seed)`` turns :func:`odg.sim.procgen.generate_office` (``eval`` seed range,
disjoint from the policy's ``train`` rooms) into a complete, validated :class:`Layout` with three
start-goal pairs, numbered as in the paper (§4.1):

- path 1, *direct*: a straight line of sight with clearance; its planned path is one RDP segment;
- path 2, *one turn*: its planned path is exactly two RDP segments (turn >= ``min_turn_deg``,
  each at least ``min_leg_length`` long);
- path 3, *multi-segment*: three or more RDP segments, at least two of its turns >=
  ``min_turn_deg``; the longest of the three.

Paths 2 and 3 have no straight line of sight (the start-goal chord hits an obstacle's robot
margin on the true scene), so their turns go around furniture rather than along inflation cost.

A pair's kind is the number of RDP segments (:func:`odg.planning.segment.segment_path`, ε of
``conf/segmenter/rdp.yaml``) of its path planned exactly as an episode plans it: on the overhead
occupancy grid of the layout's auto-placed overhead camera (``conf/mapper/overhead.yaml``
defaults), with the grid planner's defaults (``conf/planner/grid.yaml``). Every start and goal
has ``endpoint_clearance`` on the true scene and on the map, and every pair is reachable on the
true scene (:func:`odg.sim.groundtruth.scene_grid`). Post-map obstacles (1-3, drawn per seed,
sizes as ``conf/env/randobs.yaml``) are placed by the same code and the same reachability test
as :func:`odg.eval.episode.prepare_scene`, so the generator knows that the episode's placement
succeeds and keeps every pair reachable; a placement seed that fails is replaced by the next.

Deterministic per seed; about 0.1-1 s per layout (one overhead render, a few dozen grid plans).
Results are memoised in memory only. The layout does not depend on the method or on CLI
overrides of the planner or segmenter: a benchmark seed is one fixed office.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from odg.errors import LayoutError, PlanningError
from odg.mapping.grid import OccupancyGrid
from odg.planning.global_planner import inflated_costmap, plan_path, shortest_path_length
from odg.planning.segment import DEFAULT_EPSILON, segment_path
from odg.sim.groundtruth import scene_grid
from odg.sim.layout import ROBOT_RADIUS, Layout, Obstacle, PathSpec, PLACEMENTS, PostMapObstacles, RandomObstacles
from odg.sim.obstacles import place_random_obstacles
from odg.sim.procgen import SEED_OFFSETS, generate_office

#: exclusive upper bound of a benchmark seed: keeps ``SEED_OFFSETS["eval"] + seed`` inside the
#: eval range, so no benchmark office can be a training (or validation) room
MAX_SEED = 1_000_000


@dataclass(frozen=True)
class PathRules:
    """What makes a good start-goal pair of each kind (lengths in metres)."""

    epsilon: float = DEFAULT_EPSILON  # RDP tolerance used to classify (conf/segmenter/rdp.yaml)
    robot_radius: float = ROBOT_RADIUS
    endpoint_clearance: float = 0.35  # start/goal distance to any obstacle, true scene and map
    endpoint_separation: float = 1.0  # between the endpoints of different pairs
    direct_clearance: float = 0.3  # along the straight line of a direct pair (true scene)
    direct_length: tuple[float, float] = (2.0, 4.5)
    turn_length: tuple[float, float] = (2.5, 7.0)  # planned length of a one-turn pair
    multi_min_length: float = 4.0  # planned length of a multi-segment pair
    multi_min_fraction: float = 0.45  # ... and its start-goal distance over the room diagonal
    min_turn_deg: float = 20.0  # the turn of a path-2 pair; >= 2 such turns on a path-3 pair
    min_leg_length: float = 0.75  # each of the two segments of a path-2 pair
    blocked_line_of_sight: bool = True  # paths 2 and 3: the straight start-goal line hits an obstacle
    tries_per_kind: int = 400
    post_map_tries: int = 4


@dataclass(frozen=True)
class ProcgenPath:
    """One generated pair: ``kind`` (1-3 = its path index), its RDP ``num_segments`` on the map,
    the planned length and the true-scene shortest length ℓ without post-map obstacles."""

    kind: int
    start: tuple[float, float, float]
    goal: tuple[float, float]
    num_segments: int
    planned_length_m: float
    shortest_length_m: float


@dataclass(frozen=True)
class ProcgenEnv:
    """A generated benchmark environment: the layout, its pairs, the post-map obstacles an
    episode will place (default pipeline), the office seed used and the generation time."""

    layout: Layout
    paths: tuple[ProcgenPath, ...]
    post_map: tuple[Obstacle, ...]
    office_seed: int
    seconds: float


def path_kind(num_segments: int) -> int:
    """Kind of a pair from the RDP segment count of its planned path: 1, 2, or 3 (>= 3)."""
    return int(min(max(num_segments, 1), 3))


def check_seed(seed) -> int:
    """``seed`` as an int in [0, MAX_SEED), else a one-line :class:`LayoutError`."""
    ok = isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and 0 <= int(seed) < MAX_SEED
    if not ok:
        raise LayoutError(f"env.seed must be an integer in [0, {MAX_SEED}), got {seed!r}")
    return int(seed)


def overhead_map(layout: Layout) -> OccupancyGrid:
    """The occupancy grid an episode builds of ``layout`` (default mapper, every overhead
    camera fused as :func:`odg.eval.episode.build_map` does)."""
    from odg.mapping.grid import OCCUPIED, UNKNOWN
    from odg.mapping.overhead import overhead_occupancy
    from odg.sim.world import World

    t = layout.room.wall_thickness
    bounds = (-t, -t, layout.room.size[0] + t, layout.room.size[1] + t)
    with World(layout) as world:
        grids = []
        for i in range(len(layout.overhead_cameras)):
            f = world.capture_overhead(i)
            grids.append(overhead_occupancy(f.depth, f.intrinsics, f.calibration, bounds=bounds))
    g = grids[0].grid.copy()
    for o in (x.grid for x in grids[1:]):
        g = np.where((g == OCCUPIED) | (o == OCCUPIED), OCCUPIED, np.where(g == UNKNOWN, o, g)).astype(np.int8)
    return OccupancyGrid(g, grids[0].origin_xy, grids[0].resolution)


class _Scene:
    """True-scene and map rasters of one office, with the tests a pair must pass."""

    def __init__(self, office: Layout, rules: PathRules):
        self.rules = rules
        self.office = office
        self.true = scene_grid(office)
        cm = inflated_costmap(self.true, robot_radius=rules.robot_radius, unknown_is_lethal=True)
        self.true_clear = cm.clearance_m
        self.true_free = cm.clearance_m >= rules.robot_radius
        self.map = overhead_map(office)
        map_clear = inflated_costmap(self.map, robot_radius=rules.robot_radius).clearance_m
        rows, cols = np.nonzero(self.true_clear >= rules.endpoint_clearance)
        pts = self.true.cell_to_world(rows, cols)
        r, c = self.map.world_to_cell(pts)  # the rasters may differ by a cell at the far edges
        inside = (r >= 0) & (r < self.map.shape[0]) & (c >= 0) & (c < self.map.shape[1])
        pts, r, c = pts[inside], r[inside], c[inside]
        self.candidates = pts[map_clear[r, c] >= rules.endpoint_clearance]

    def clearance_along(self, a: np.ndarray, b: np.ndarray) -> float:
        n = max(2, int(math.ceil(np.hypot(*(b - a)) / 0.025)) + 1)
        pts = a + np.linspace(0, 1, n)[:, None] * (b - a)
        r, c = self.true.world_to_cell(pts)
        return float(self.true_clear[r, c].min())

    def plan(self, start: np.ndarray, goal: np.ndarray):
        """(planned path, segmentation) on the map, or None when unplannable."""
        try:
            p = plan_path(self.map, start, goal, robot_radius=self.rules.robot_radius)
        except PlanningError:
            return None
        return p, segment_path(p.points, epsilon=self.rules.epsilon)

    def shortest(self, start, goal, extra=()) -> float | None:
        free = self.true_free
        if extra:
            tg = scene_grid(self.office, extra)
            free = inflated_costmap(tg, robot_radius=self.rules.robot_radius).clearance_m >= self.rules.robot_radius
        try:
            return shortest_path_length(free, self.true.resolution, self.true.origin_xy, start, goal)
        except PlanningError:
            return None


def _accept(kind: int, scene: _Scene, s: np.ndarray, g: np.ndarray):
    """(:class:`ProcgenPath`, dense planned route) if (s, g) is a good pair of ``kind``, else None."""
    rules = scene.rules
    dist = float(np.hypot(*(g - s)))
    diag = float(np.hypot(*scene.office.room.size))
    if kind == 1:
        lo, hi = rules.direct_length
        if not lo <= dist <= hi or scene.clearance_along(s, g) < rules.direct_clearance:
            return None
    elif kind == 2 and dist < 0.6 * rules.turn_length[0]:
        return None
    elif kind == 3 and dist < max(rules.multi_min_fraction * diag, 0.6 * rules.multi_min_length):
        return None
    if kind > 1 and rules.blocked_line_of_sight and scene.clearance_along(s, g) >= rules.robot_radius:
        return None  # the turns go around something, not just along the inflation cost
    planned = scene.plan(s, g)
    if planned is None:
        return None
    p, seg = planned
    n = seg.num_segments
    if path_kind(n) != kind:
        return None
    turns = np.abs(np.degrees(np.remainder(np.diff(seg.headings) + math.pi, 2 * math.pi) - math.pi))
    if kind == 2:
        lo, hi = rules.turn_length
        legs = np.hypot(*np.diff(seg.points[seg.breakpoints], axis=0).T)
        if not lo <= p.length_m <= hi or turns[0] < rules.min_turn_deg or legs.min() < rules.min_leg_length:
            return None
    if kind == 3 and (p.length_m < rules.multi_min_length or np.sum(turns >= rules.min_turn_deg) < 2):
        return None
    ell = scene.shortest(s, g)
    if ell is None:
        return None
    yaw = round(math.degrees(float(seg.headings[0])), 1)  # the robot starts facing its first segment
    return ProcgenPath(kind, (float(s[0]), float(s[1]), yaw), (float(g[0]), float(g[1])), n, float(p.length_m), ell), p.points


def _room_for_obstacle(route: np.ndarray, endpoints: np.ndarray, gap: float) -> bool:
    """Whether the middle of ``route`` (where post-map obstacles go: 0.3-0.7 of its length) has
    a point ``gap`` away from every endpoint."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(route, axis=0).T))])
    mid = route[(s >= 0.3 * s[-1]) & (s <= 0.7 * s[-1])]
    if not len(mid) or not len(endpoints):
        return bool(len(mid))
    d = np.hypot(*(mid[:, None] - endpoints[None]).transpose(2, 0, 1)).min(axis=1)
    return bool(d.max() >= gap)


def _find_pairs(scene: _Scene, rng: np.random.Generator) -> list[ProcgenPath] | None:
    """One pair of each kind (hardest first), endpoints apart, every route with room for a
    post-map obstacle away from all endpoints; None if a kind is not found."""
    rules = scene.rules
    cand = np.round(scene.candidates, 3)
    if len(cand) < 2:
        return None
    found: dict[int, ProcgenPath] = {}
    routes: dict[int, np.ndarray] = {}
    gap = 0.8 + 0.3  # RandomObstacles.min_clearance_to_start_goal + an obstacle's half-diagonal
    for kind in (3, 2, 1):
        ends = np.array([e for p in found.values() for e in (p.start[:2], p.goal)]).reshape(-1, 2)
        hi = min(p.planned_length_m for p in found.values()) if found else math.inf
        for _ in range(rules.tries_per_kind):
            s, g = cand[rng.integers(len(cand))], cand[rng.integers(len(cand))]
            if len(ends) and np.hypot(*(ends[:, None] - np.stack([s, g])[None]).transpose(2, 0, 1)).min() < rules.endpoint_separation:
                continue
            got = _accept(kind, scene, s, g)
            if got is None or got[0].planned_length_m > hi:
                continue
            p, route = got
            all_ends = np.concatenate([ends, np.stack([s, g])])
            if all(_room_for_obstacle(r, all_ends, gap) for r in [*routes.values(), route]):
                found[kind], routes[kind] = p, route
                break
        else:
            return None
    return [found[k] for k in (1, 2, 3)]


def _place_post_map(scene: _Scene, layout: Layout, rng: np.random.Generator, count_range,
                    placement: str = "route") -> tuple[Layout, list[Obstacle]] | None:
    """``layout`` with a post-map spec whose placement (as the episode does it) succeeds."""
    rules = scene.rules
    lo, hi = int(count_range[0]), int(count_range[1])
    count = int(rng.integers(lo, hi + 1))
    planned = [scene.plan(np.asarray(p.start[:2]), np.asarray(p.goal))[0].points for p in layout.paths]

    def all_reachable(extra) -> bool:
        return all(scene.shortest(p.start[:2], p.goal, extra) is not None for p in layout.paths)

    for _ in range(rules.post_map_tries):
        spec = RandomObstacles(count=count, seed=int(rng.integers(2**31 - 1)), near_path=True,
                               min_clearance_to_start_goal=0.8, size_range=(0.35, 0.5),
                               height_range=(0.4, 0.8), lateral_offset=0.08, placement=placement)
        candidate = replace(layout, post_map_obstacles=PostMapObstacles(random=spec))
        try:
            return candidate, place_random_obstacles(candidate, planned, all_reachable)
        except LayoutError:
            continue
    return None


@lru_cache(maxsize=64)
def build_procgen(seed: int, post_map_count: tuple[int, int] = (1, 3), rules: PathRules = PathRules(),
                  split: str = "eval", post_map_placement: str = "route") -> ProcgenEnv:
    """The benchmark environment of ``seed`` with everything the generator checked.

    ``split`` is ``eval`` (the offices the tables report) or ``val`` (the disjoint range on which
    parameters are chosen). If the office of ``seed`` admits no pair of some kind (rare: a very
    cluttered or empty room), the next office of a derived seed chain is tried, inside the same
    range. ``post_map_placement`` (:class:`~odg.sim.layout.RandomObstacles`): ``route`` (the
    benchmark's) or ``corner`` (each obstacle at a corner of its route: the val offices on which
    a detour's side is chosen).
    """
    if split not in ("eval", "val"):
        raise LayoutError(f"env.split must be 'eval' or 'val', got {split!r}")
    if post_map_placement not in PLACEMENTS:
        raise LayoutError(f"env.generator.post_map_placement must be one of {', '.join(PLACEMENTS)}, "
                          f"got {post_map_placement!r}")
    seed = check_seed(seed)
    lo, hi = (int(v) for v in post_map_count)
    if not 0 <= lo <= hi:
        raise LayoutError(f"post_map_count must be [lo, hi] with 0 <= lo <= hi, got {list(post_map_count)}")
    t0 = time.perf_counter()
    rng = np.random.default_rng([SEED_OFFSETS[split] + seed, 7])
    office_seed = seed
    prefix = "procgen" if split == "eval" else f"procgen_{split}"
    for attempt in range(20):
        office = generate_office(office_seed, split=split)
        scene = _Scene(office, rules)
        pairs = _find_pairs(scene, rng)
        if pairs is not None:
            layout = replace(office, name=f"{prefix}_{seed}", source=f"{prefix}(seed={seed})",
                             paths=tuple(PathSpec(start=p.start, goal=p.goal) for p in pairs))
            placed = _place_post_map(scene, layout, rng, (lo, hi), post_map_placement) if hi > 0 else (layout, [])
            if placed is not None:
                layout, post = placed
                return ProcgenEnv(layout, tuple(pairs), tuple(post), office_seed, time.perf_counter() - t0)
        office_seed = (office_seed * 7919 + 104_729 + attempt) % MAX_SEED
    raise LayoutError(f"procgen(seed={seed}): no office with a pair of every path kind after 20 offices")


def procgen_layout(seed, post_map_count=(1, 3), split: str = "eval", post_map_placement: str = "route") -> Layout:
    """Hydra ``env.generator`` target: the validated :class:`Layout` of benchmark ``seed``."""
    seed = check_seed(seed)
    if isinstance(post_map_count, (str, bytes)) or len(post_map_count) != 2:
        raise LayoutError(f"post_map_count must be [lo, hi], got {post_map_count!r}")
    return build_procgen(seed, (int(post_map_count[0]), int(post_map_count[1])), split=str(split),
                         post_map_placement=str(post_map_placement)).layout
