"""Layout schema (docs/architecture.md §3): a room, its furniture, post-map obstacles and start-goal paths.

A layout is data, not code. :func:`parse_layout` validates a plain mapping (a Hydra ``env`` node
or a YAML file) into frozen dataclasses; every problem raises :class:`LayoutError` with one line
naming the file, the field and the bad value. Pure Python/numpy: no simulator import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from odg.errors import LayoutError

BOX_KINDS = ("table", "chair", "box", "cabinet")
ROUND_KINDS = ("bin",)
KINDS = BOX_KINDS + ROUND_KINDS
ROBOT_RADIUS = 0.17


@dataclass(frozen=True)
class Room:
    size: tuple[float, float]
    wall_height: float = 2.5
    wall_thickness: float = 0.1


@dataclass(frozen=True)
class OverheadCameraSpec:
    """Pinhole depth camera above the room. ``position`` None = above the room centre;
    ``height`` None = high enough to see the whole room (see :func:`auto_overhead`)."""

    height: float | None = None
    hfov_deg: float = 90.0
    width: int = 640
    height_px: int = 480
    tilt_deg: tuple[float, float] = (0.0, 0.0)  # (about world x, about world y)
    position: tuple[float, float] | None = None


@dataclass(frozen=True)
class Obstacle:
    """A furniture item or post-map obstacle. Box-like kinds use ``size`` (x, y extent before
    yaw); ``bin`` uses ``radius``."""

    kind: str
    center: tuple[float, float]
    height: float
    size: tuple[float, float] | None = None
    radius: float | None = None
    yaw_deg: float = 0.0
    color: tuple[float, float, float] | None = None

    def footprint(self) -> np.ndarray:
        """Polygon (K, 2) of the floor footprint in world metres."""
        cx, cy = self.center
        if self.kind in ROUND_KINDS:
            a = np.linspace(0, 2 * np.pi, 24, endpoint=False)
            return np.stack([cx + self.radius * np.cos(a), cy + self.radius * np.sin(a)], 1)
        hx, hy = self.size[0] / 2, self.size[1] / 2
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        local = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        return local @ np.array([[c, s], [-s, c]]) + np.array([cx, cy])

    def bounding_radius(self) -> float:
        if self.kind in ROUND_KINDS:
            return float(self.radius)
        return float(math.hypot(*self.size) / 2)


@dataclass(frozen=True)
class RandomObstacles:
    """Seeded generator of post-map obstacles placed on the planned paths (§4.1)."""

    count: int = 0
    seed: int = 0
    near_path: bool = True
    min_clearance_to_start_goal: float = 0.8
    size_range: tuple[float, float] = (0.3, 0.5)
    height_range: tuple[float, float] = (0.4, 0.8)
    lateral_offset: float = 0.1
    # "route": centred at a uniform 30-70 % of a route's length (the paper's post-map obstacles);
    # "corner": at an interior corner of the route (its Douglas-Peucker breakpoints), where a
    # detour must choose a side; a route without one falls back to "route"
    placement: str = "route"


PLACEMENTS = ("route", "corner")


@dataclass(frozen=True)
class PostMapObstacles:
    fixed: tuple[Obstacle, ...] = ()
    random: RandomObstacles = field(default_factory=RandomObstacles)
    mass: float = 1.5  # kg per obstacle: light enough for the robot to push (a bin, a bag); 0 = immovable
    # True: the random obstacles are re-drawn for every episode from (random.seed, episode seed),
    # within the same rules, so seeds are replicates of the scene, not reruns of one placement
    reseed_per_episode: bool = False


@dataclass(frozen=True)
class DynamicObstacles:
    """Person-sized kinematic obstacles that walk across the episode's planned route after
    mapping (beyond the paper; ``odg/sim/movers.py``). ``count`` 0 = none (every paper env)."""

    count: int = 0
    seed: int = 0
    reseed_per_episode: bool = False  # True: crossings drawn from (seed, path, episode seed)
    shape: str = "cylinder"  # cylinder (radius) | box (2 radius x 2 radius footprint)
    radius: float = 0.25
    height: float = 1.7
    speed_range: tuple[float, float] = (0.3, 0.6)  # m/s, drawn per mover
    trigger_distance: float = 2.0  # the walk starts when the robot is this close to the crossing
    lateral_distance: float = 1.5  # it walks from this far on one side of the route to the other
    angle_jitter_deg: float = 30.0  # crossing angle: perpendicular +- up to this
    route_fraction: tuple[float, float] = (0.35, 0.75)  # where on the route (arc-length fraction)


DYNAMIC_SHAPES = ("cylinder", "box")


@dataclass(frozen=True)
class PathSpec:
    start: tuple[float, float, float]  # x, y, yaw_deg
    goal: tuple[float, float]


@dataclass(frozen=True)
class BenchmarkCourse:
    """A benchmark's own reference for a layout imported from it (``odg/sim/gazebo_world.py``:
    BARN): its ``reference_path`` for path 1 (room frame, start and goal included; None: the
    benchmark gives none, and scores use the true shortest path), the speed ``v_ref`` its own
    t_opt assumes (BARN: 2 m/s, its Jackal's top speed) and the ``offset`` room = source + offset."""

    name: str
    reference_path: tuple[tuple[float, float], ...] | None = None
    v_ref: float | None = None
    offset: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Layout:
    name: str
    room: Room
    furniture: tuple[Obstacle, ...]
    paths: tuple[PathSpec, ...]
    post_map_obstacles: PostMapObstacles = field(default_factory=PostMapObstacles)
    overhead_cameras: tuple[OverheadCameraSpec, ...] = (OverheadCameraSpec(),)
    source: str = "<layout>"
    dynamic_obstacles: DynamicObstacles = field(default_factory=DynamicObstacles)
    benchmark: BenchmarkCourse | None = None  # None: a project layout (no benchmark score)

    def path(self, index: int) -> PathSpec:
        """1-based path index as on the command line (``path=1``)."""
        if not 1 <= index <= len(self.paths):
            raise LayoutError(
                f"{self.source}: path={index} does not exist; this layout has paths 1..{len(self.paths)}"
            )
        return self.paths[index - 1]


# ---------------------------------------------------------------------------------------------
# validation


class _Ctx:
    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, msg: str) -> LayoutError:
        return LayoutError(f"{self.source}: {where}: {msg}")

    def get(self, node: Mapping, key: str, where: str, required: bool = True, default: Any = None):
        if not isinstance(node, Mapping):
            raise self.fail(where, f"expected a mapping, got {node!r}")
        if key not in node or node[key] is None:
            if required:
                raise self.fail(f"{where}{key}", "missing required field")
            return default
        return node[key]

    def number(self, v: Any, where: str, positive: bool = False, nonneg: bool = False) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
            raise self.fail(where, f"expected a number, got {v!r}")
        if positive and v <= 0:
            raise self.fail(where, f"must be > 0, got {v!r}")
        if nonneg and v < 0:
            raise self.fail(where, f"must be >= 0, got {v!r}")
        return float(v)

    def integer(self, v: Any, where: str, nonneg: bool = True) -> int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(where, f"expected an integer, got {v!r}")
        if nonneg and v < 0:
            raise self.fail(where, f"must be >= 0, got {v!r}")
        return int(v)

    def vec(self, v: Any, n: int, where: str, positive: bool = False) -> tuple[float, ...]:
        if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or len(v) != n:
            raise self.fail(where, f"expected a list of {n} numbers, got {v!r}")
        return tuple(self.number(x, f"{where}[{i}]", positive=positive) for i, x in enumerate(v))


def _parse_obstacle(ctx: _Ctx, node: Mapping, where: str) -> Obstacle:
    kind = ctx.get(node, "kind", where + ".")
    if kind not in KINDS:
        raise ctx.fail(f"{where}.kind", f"unknown kind {kind!r}; choose one of {', '.join(KINDS)}")
    center = ctx.vec(ctx.get(node, "center", where + "."), 2, f"{where}.center")
    height = ctx.number(ctx.get(node, "height", where + "."), f"{where}.height", positive=True)
    color = node.get("color") if isinstance(node, Mapping) else None
    if color is not None:
        color = ctx.vec(color, 3, f"{where}.color")
    yaw = ctx.number(node.get("yaw_deg", 0.0), f"{where}.yaw_deg")
    if kind in ROUND_KINDS:
        radius = ctx.number(ctx.get(node, "radius", where + "."), f"{where}.radius", positive=True)
        return Obstacle(kind, center, height, radius=radius, yaw_deg=yaw, color=color)
    size = ctx.vec(ctx.get(node, "size", where + "."), 2, f"{where}.size", positive=True)
    return Obstacle(kind, center, height, size=size, yaw_deg=yaw, color=color)


def _inside_room(room: Room, pts: np.ndarray, margin: float = 0.0) -> bool:
    pts = np.atleast_2d(pts)
    return bool(
        np.all(pts[:, 0] >= margin - 1e-9)
        and np.all(pts[:, 1] >= margin - 1e-9)
        and np.all(pts[:, 0] <= room.size[0] - margin + 1e-9)
        and np.all(pts[:, 1] <= room.size[1] - margin + 1e-9)
    )


def point_obstacle_distance(xy: Sequence[float], obstacle: Obstacle) -> float:
    """Euclidean distance from a point to an obstacle's footprint (0 inside)."""
    from shapely.geometry import Point, Polygon

    return float(Polygon(obstacle.footprint()).distance(Point(float(xy[0]), float(xy[1]))))


def parse_dynamic_obstacles(node: Any, source: str = "<layout>") -> DynamicObstacles:
    """Validate an env's ``dynamic_obstacles`` block (absent or null: none)."""
    ctx, w, d = _Ctx(source), "dynamic_obstacles", DynamicObstacles()
    if node is None:
        return d
    if not isinstance(node, Mapping):
        raise ctx.fail(w, f"expected a mapping, got {node!r}")
    unknown = sorted(set(node) - set(DynamicObstacles.__dataclass_fields__))
    if unknown:
        raise ctx.fail(f"{w}.{unknown[0]}", f"unknown field; known: {', '.join(DynamicObstacles.__dataclass_fields__)}")
    shape = node.get("shape", d.shape)
    if shape not in DYNAMIC_SHAPES:
        raise ctx.fail(f"{w}.shape", f"unknown shape {shape!r}; choose one of {', '.join(DYNAMIC_SHAPES)}")
    reseed = node.get("reseed_per_episode", d.reseed_per_episode)
    if not isinstance(reseed, bool):
        raise ctx.fail(f"{w}.reseed_per_episode", f"must be true or false, got {reseed!r}")

    def pair(key, lo_bound):
        v = ctx.vec(node.get(key, getattr(d, key)), 2, f"{w}.{key}")
        if not lo_bound <= v[0] <= v[1]:
            raise ctx.fail(f"{w}.{key}", f"expected [lo, hi] with {lo_bound} <= lo <= hi, got {list(v)}")
        return v

    out = DynamicObstacles(
        count=ctx.integer(node.get("count", d.count), f"{w}.count"),
        seed=ctx.integer(node.get("seed", d.seed), f"{w}.seed"),
        reseed_per_episode=reseed, shape=shape,
        radius=ctx.number(node.get("radius", d.radius), f"{w}.radius", positive=True),
        height=ctx.number(node.get("height", d.height), f"{w}.height", positive=True),
        speed_range=pair("speed_range", 1e-9),
        trigger_distance=ctx.number(node.get("trigger_distance", d.trigger_distance), f"{w}.trigger_distance", positive=True),
        lateral_distance=ctx.number(node.get("lateral_distance", d.lateral_distance), f"{w}.lateral_distance", positive=True),
        angle_jitter_deg=ctx.number(node.get("angle_jitter_deg", d.angle_jitter_deg), f"{w}.angle_jitter_deg", nonneg=True),
        route_fraction=pair("route_fraction", 0.0),
    )
    if out.route_fraction[1] > 1.0:
        raise ctx.fail(f"{w}.route_fraction", f"must lie in [0, 1], got {list(out.route_fraction)}")
    if out.angle_jitter_deg >= 90.0:
        raise ctx.fail(f"{w}.angle_jitter_deg", f"must be < 90 (the walk must cross the route), got {out.angle_jitter_deg}")
    return out


def parse_layout(node: Mapping, source: str = "<layout>") -> Layout:
    """Validate a layout mapping into a :class:`Layout`; raise :class:`LayoutError` on any fault."""
    ctx = _Ctx(source)
    if not isinstance(node, Mapping):
        raise LayoutError(f"{source}: expected a mapping at the top level, got {type(node).__name__}")
    name = ctx.get(node, "name", "")
    if not isinstance(name, str):
        raise ctx.fail("name", f"expected a string, got {name!r}")
    rn = ctx.get(node, "room", "")
    room = Room(
        size=ctx.vec(ctx.get(rn, "size", "room."), 2, "room.size", positive=True),
        wall_height=ctx.number(rn.get("wall_height", 2.5), "room.wall_height", positive=True),
        wall_thickness=ctx.number(rn.get("wall_thickness", 0.1), "room.wall_thickness", positive=True),
    )

    furn_nodes = node.get("furniture") or []
    if not isinstance(furn_nodes, Sequence) or isinstance(furn_nodes, str):
        raise ctx.fail("furniture", f"expected a list, got {furn_nodes!r}")
    furniture = tuple(_parse_obstacle(ctx, f, f"furniture[{i}]") for i, f in enumerate(furn_nodes))
    for i, f in enumerate(furniture):
        if not _inside_room(room, f.footprint()):
            raise ctx.fail(
                f"furniture[{i}]", f"{f.kind} at {list(f.center)} lies (partly) outside the {room.size[0]} x {room.size[1]} m room"
            )

    pm = node.get("post_map_obstacles") or {}
    fixed_nodes = pm.get("fixed") or [] if isinstance(pm, Mapping) else []
    fixed = tuple(_parse_obstacle(ctx, f, f"post_map_obstacles.fixed[{i}]") for i, f in enumerate(fixed_nodes))
    rnode = pm.get("random") or {} if isinstance(pm, Mapping) else {}
    rdef = RandomObstacles()
    random = RandomObstacles(
        count=ctx.integer(rnode.get("count", rdef.count), "post_map_obstacles.random.count"),
        seed=ctx.integer(rnode.get("seed", rdef.seed), "post_map_obstacles.random.seed"),
        near_path=bool(rnode.get("near_path", rdef.near_path)),
        min_clearance_to_start_goal=ctx.number(
            rnode.get("min_clearance_to_start_goal", rdef.min_clearance_to_start_goal),
            "post_map_obstacles.random.min_clearance_to_start_goal", nonneg=True),
        size_range=ctx.vec(rnode.get("size_range", rdef.size_range), 2, "post_map_obstacles.random.size_range", positive=True),
        height_range=ctx.vec(rnode.get("height_range", rdef.height_range), 2, "post_map_obstacles.random.height_range", positive=True),
        lateral_offset=ctx.number(rnode.get("lateral_offset", rdef.lateral_offset), "post_map_obstacles.random.lateral_offset", nonneg=True),
        placement=str(rnode.get("placement", rdef.placement)),
    )
    if random.placement not in PLACEMENTS:
        raise ctx.fail("post_map_obstacles.random.placement",
                       f"expected one of {', '.join(PLACEMENTS)}, got {random.placement!r}")
    reseed = pm.get("reseed_per_episode", False) if isinstance(pm, Mapping) else False
    if not isinstance(reseed, bool):
        raise LayoutError(f"{source}: post_map_obstacles.reseed_per_episode must be true or false, got {reseed!r}")
    mass = ctx.number(pm.get("mass", PostMapObstacles.mass) if isinstance(pm, Mapping) else PostMapObstacles.mass,
                      "post_map_obstacles.mass", nonneg=True)

    path_nodes = ctx.get(node, "paths", "")
    if not isinstance(path_nodes, Sequence) or isinstance(path_nodes, str) or not path_nodes:
        raise ctx.fail("paths", f"expected a non-empty list of {{start, goal}}, got {path_nodes!r}")
    paths = []
    for i, p in enumerate(path_nodes):
        start = ctx.vec(ctx.get(p, "start", f"paths[{i}]."), 3, f"paths[{i}].start")
        goal = ctx.vec(ctx.get(p, "goal", f"paths[{i}]."), 2, f"paths[{i}].goal")
        for label, xy in (("start", start[:2]), ("goal", goal)):
            if not _inside_room(room, np.array(xy), margin=ROBOT_RADIUS):
                raise ctx.fail(
                    f"paths[{i}].{label}",
                    f"{list(xy)} is outside the room (0..{room.size[0]}, 0..{room.size[1]} m, robot radius {ROBOT_RADIUS} m from the walls)",
                )
            for j, f in enumerate(furniture + fixed):
                d = point_obstacle_distance(xy, f)
                if d < ROBOT_RADIUS:
                    which = f"furniture[{j}]" if j < len(furniture) else f"post_map_obstacles.fixed[{j - len(furniture)}]"
                    raise ctx.fail(
                        f"paths[{i}].{label}",
                        f"{list(xy)} overlaps {which} ({f.kind} at {list(f.center)}): it is {d:.2f} m away, the robot needs {ROBOT_RADIUS} m",
                    )
        paths.append(PathSpec(start=start, goal=goal))

    cam_nodes = node.get("overhead_cameras")
    if cam_nodes is None:
        single = node.get("overhead_camera")
        cam_nodes = [single] if single is not None else [{}]
    cams = []
    for i, c in enumerate(cam_nodes):
        w = f"overhead_cameras[{i}]" if "overhead_cameras" in node else "overhead_camera"
        if not isinstance(c, Mapping):
            raise ctx.fail(w, f"expected a mapping, got {c!r}")
        d = OverheadCameraSpec()
        cams.append(OverheadCameraSpec(
            height=None if c.get("height") is None else ctx.number(c["height"], f"{w}.height", positive=True),
            hfov_deg=ctx.number(c.get("hfov_deg", d.hfov_deg), f"{w}.hfov_deg", positive=True),
            width=ctx.integer(c.get("width", d.width), f"{w}.width"),
            height_px=ctx.integer(c.get("height_px", d.height_px), f"{w}.height_px"),
            tilt_deg=ctx.vec(c.get("tilt_deg", d.tilt_deg), 2, f"{w}.tilt_deg"),
            position=None if c.get("position") is None else ctx.vec(c["position"], 2, f"{w}.position"),
        ))
        if cams[-1].width <= 0 or cams[-1].height_px <= 0:
            raise ctx.fail(w, "width and height_px must be > 0")
    return Layout(
        name=name, room=room, furniture=furniture, paths=tuple(paths),
        post_map_obstacles=PostMapObstacles(fixed=fixed, random=random, mass=mass, reseed_per_episode=reseed),
        overhead_cameras=tuple(cams), source=source,
        dynamic_obstacles=parse_dynamic_obstacles(node.get("dynamic_obstacles"), source),
    )


def load_layout_file(path: str | Path) -> Layout:
    """Read and validate a layout YAML file."""
    p = Path(path)
    try:
        node = yaml.safe_load(p.read_text())
    except FileNotFoundError:
        raise LayoutError(f"{p}: layout file not found") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise LayoutError(f"{p}: not valid YAML{where}: {getattr(e, 'problem', e)}") from None
    node = {k: v for k, v in (node or {}).items() if k != "defaults"}
    return parse_layout(node, source=str(p))


def env_source_file(name: str) -> str:
    """The file an ``env`` option was composed from (searching Hydra's config sources when a
    Hydra app is running), for error messages; ``env=<name>`` when it cannot be told."""
    try:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            choice = HydraConfig.get().runtime.choices.get("env", name)
            for src in HydraConfig.get().runtime.config_sources:
                if src.provider != "schema" and str(src.schema) == "file":
                    f = Path(src.path) / "env" / f"{choice}.yaml"
                    if f.is_file():
                        return str(f)
    except Exception:  # noqa: BLE001 - only used to word a message
        pass
    return f"env={name}"


#: fields a generated env (one with ``generator``) must not carry: the generator makes them
_GENERATED_FIELDS = ("room", "furniture", "paths", "post_map_obstacles", "overhead_camera", "overhead_cameras")


def generated_layout(gen: Any, name: Any, source: str) -> Layout:
    """Call an env node's ``generator: {_target_: module.function, **kwargs}`` and check that it
    returns a :class:`Layout`; the layout takes the env's ``name``. One-line :class:`LayoutError`
    for a bad entry; a generator's own :class:`~odg.errors.OdgError` gets ``source`` prefixed."""
    import importlib

    from odg.errors import OdgError

    if not isinstance(gen, Mapping) or not isinstance(gen.get("_target_"), str):
        raise LayoutError(f"{source}: generator: expected a mapping with a _target_ (module.function), got {gen!r}")
    kwargs = {k: v for k, v in gen.items() if k != "_target_"}
    module, _, attr = gen["_target_"].rpartition(".")
    try:
        fn = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError, ValueError):
        raise LayoutError(f"{source}: generator._target_: cannot import {gen['_target_']!r}") from None
    try:
        layout = fn(**kwargs)
    except OdgError as e:
        raise LayoutError(f"{source}: {e}") from None
    except TypeError as e:
        raise LayoutError(f"{source}: generator {gen['_target_']}: {str(e).splitlines()[0]}") from None
    if not isinstance(layout, Layout):
        raise LayoutError(f"{source}: generator {gen['_target_']} returned {type(layout).__name__}, not a Layout")
    from dataclasses import replace

    return replace(layout, name=str(name) if name is not None else layout.name,
                   source=f"{source} ({layout.source})")


def layout_from_cfg(env_cfg: Any) -> Layout:
    """Validate a Hydra ``env`` node (or build it with its ``generator``, see
    :func:`generated_layout`); the error names the env config it came from."""
    from omegaconf import OmegaConf

    if OmegaConf.is_config(env_cfg):
        try:
            node = OmegaConf.to_container(env_cfg, resolve=True)
        except Exception as e:  # noqa: BLE001 - an interpolation that does not resolve
            raise LayoutError(f"env: {str(e).splitlines()[0]}") from None
    else:
        node = dict(env_cfg)
    src = node.pop("_source", None) or env_source_file(node.get("name", "?"))
    if node.get("generator") is not None:
        extra = [k for k in _GENERATED_FIELDS if k in node]
        if extra:
            raise LayoutError(f"{src}: {extra[0]}: not allowed beside generator (the generator makes the layout)")
        layout = generated_layout(node["generator"], node.get("name"), src)
        if node.get("dynamic_obstacles") is None:
            return layout
        from dataclasses import replace

        return replace(layout, dynamic_obstacles=parse_dynamic_obstacles(node["dynamic_obstacles"], src))
    return parse_layout(node, source=src)
