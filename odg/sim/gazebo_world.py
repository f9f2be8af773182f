"""Gazebo SDF worlds -> :class:`~odg.sim.layout.Layout` (docs/architecture.md §10), and the BARN courses.

**The importer** (:func:`read_world`, :func:`parse_world`) reads the static cylinders and boxes of an
SDF ``.world`` file with :mod:`xml.etree` only (no ROS, no Gazebo): every ``<model>`` under
``<world>`` (nested models too), its ``<pose>`` composed with its links' and collisions' poses, and
each collision's ``<cylinder>`` (radius, length) or ``<box>`` (size). What it skips: lights, the
ground plane (a ``<plane>`` geometry), shapes wholly below the ground (z top <= 0), ``<visual>``
elements (only the collision geometry is an obstacle; a visual's diffuse colour is kept as the
obstacle's colour). A saved world's ``<state>`` repeats every model's pose; a pose there that differs
from the model's own is an error rather than a guess of which one Gazebo applies. Anything else it
cannot represent as a vertical prism standing on the floor (a mesh or sphere, a tilted pose, a pose
``relative_to`` another frame, an ``<include>``, a non-static model, a shape floating above the
floor) is a one-line :class:`WorldFileError` naming the file and the element, e.g.
``world_3.world: model 'unit_cylinder_12': <pose> has 5 numbers, need 6``.

A Gazebo cylinder or box is centred on its pose, so a BARN cylinder (pose z = 0, length 1 m)
stands 0.5 m above the ground plane and reaches 0.5 m below it: the imported obstacle is 0.5 m tall
(its top above the floor), which both the overhead camera and the onboard depth band see.

**The BARN course** (:func:`barn_layout`, the ``env=barn`` / ``env=barn_unmapped`` generator).
The benchmark (Daffan/the-barn-challenge, MIT; ``odg/worlds/barn/``) defines, in the Gazebo frame:
cylinders of radius 0.075 m on a 0.15 m grid, x in [-4.425, -0.075] (the field spans x in [-4.5, 0]),
rows y = 0.075 + 0.15 r; columns 0 and 29 and row 0 are the boundary walls, the side walls end at
y = 9.525 and the top is open; start (-2.25, 3.0) facing +y, goal 10 m ahead (-2.25, 13.0).
The project's frame is the room's (walls from (0, 0) to the room size)::

    x_room = x_gazebo + offset[0],   y_room = y_gazebo + offset[1]      (no rotation)

with ``offset = (5.5, 0.0)`` and a 6.5 x 14.5 m room (conf/env/barn.yaml): the field is x in [1, 5.5],
y in [0, 9.6]; start (3.25, 3.0) at 90 deg, goal (3.25, 13.0). The room is a fence around the course,
not part of it: 1 m beyond each side wall and 1.5 m beyond the goal, so that the field's top stays
open as in BARN (past y = 9.6 the robot leaves the walls' corridor into open floor) and no room wall
touches anything the benchmark has; the boundary cylinders themselves are the course's walls.
``mapped`` True (``env=barn``): every cylinder is furniture, on the overhead map. False
(``env=barn_unmapped``): the boundary walls are furniture, the field's cylinders are static (mass 0)
post-map obstacles that appear after mapping.

The reference path length ℓ of world K is the benchmark's: ``path_K`` grid cells (x, y) ->
Gazebo (0.15 x - 4.575, 0.15 y + 5.075), the start prepended and the goal appended, polyline length
(its ``run.py``). A ``world_file`` has no reference path: the score then uses the project's true
shortest path ℓ on the true scene (``scene.shortest_path_m``) and the record says so.
"""

from __future__ import annotations

import functools
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from odg.errors import LayoutError
from odg.sim.layout import BenchmarkCourse, Layout, parse_layout

#: the committed BARN data (obstacle centres and reference paths of worlds 0-249, world_0.world)
DATA_DIR = Path(__file__).resolve().parents[1] / "worlds" / "barn"
NPZ = DATA_DIR / "barn_worlds_0_249.npz"
NUM_WORLDS = 250  # 250-299 are the benchmark's unseen worlds: run them from their .world files

# BARN's geometry, Gazebo frame (its run.py and world generator)
BARN_RADIUS = 0.075  # m, every cylinder
BARN_HEIGHT = 0.5  # m above the ground plane: a 1 m cylinder centred at z = 0
BARN_CELL = 2 * BARN_RADIUS  # the grid the cylinders sit on
BARN_X0 = -4.425  # x of column 0 (column 29: -0.075)
BARN_Y0 = 0.075  # y of row 0
BARN_COLUMNS = 30
BARN_START = (-2.25, 3.0, 90.0)  # x, y, yaw_deg
BARN_GOAL = (-2.25, 13.0)
BARN_V_MAX = 2.0  # m/s: the Clearpath Jackal's top speed, the benchmark's t_opt = l / 2 m/s
BARN_WALL_COLOR = (0.152, 0.379, 0.72)  # the boundary cylinders' diffuse colour in the .world files
BARN_FIELD_COLOR = (0.648, 0.192, 0.192)  # ... and the field's
_TOL = 1e-6


class WorldFileError(LayoutError):
    """An SDF world the importer cannot read: one line naming the file and the element."""


@dataclass(frozen=True)
class WorldShape:
    """One collision shape of a static model, in the world's (Gazebo) frame: ``kind`` cylinder
    (``radius``) or box (``size`` x, y before ``yaw_deg``), footprint centre ``xy``, vertical extent
    ``z_min`` .. ``z_max`` (m, ground plane z = 0)."""

    model: str
    kind: str
    xy: tuple[float, float]
    z_min: float
    z_max: float
    radius: float | None = None
    size: tuple[float, float] | None = None
    yaw_deg: float = 0.0
    color: tuple[float, float, float] | None = None


# ------------------------------------------------------------------------------------- SDF reading


class _Reader:
    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, msg: str) -> WorldFileError:
        return WorldFileError(f"{self.source}: {where}: {msg}" if where else f"{self.source}: {msg}")

    def numbers(self, el: ET.Element, n: int, where: str) -> tuple[float, ...]:
        text = (el.text or "").split()
        if len(text) != n:
            raise self.fail(where, f"<{el.tag}> has {len(text)} number{'s' if len(text) != 1 else ''}, need {n}")
        try:
            vals = tuple(float(t) for t in text)
        except ValueError:
            raise self.fail(where, f"<{el.tag}> {' '.join(text)!r} is not {n} numbers") from None
        if not all(math.isfinite(v) for v in vals):
            raise self.fail(where, f"<{el.tag}> {' '.join(text)!r} holds a non-finite number")
        return vals

    def pose(self, parent: ET.Element, where: str) -> tuple[float, float, float, float]:
        """(x, y, z, yaw) of ``parent``'s ``<pose>`` (identity if absent); only untilted poses in
        the parent's frame are read."""
        el = parent.find("pose")
        if el is None:
            return (0.0, 0.0, 0.0, 0.0)
        frame = el.get("relative_to", el.get("frame", ""))
        if frame:
            raise self.fail(where, f"<pose> relative to frame {frame!r}: only poses in the parent's frame are read")
        x, y, z, roll, pitch, yaw = self.numbers(el, 6, where)
        if abs(roll) > _TOL or abs(pitch) > _TOL:
            raise self.fail(where, f"<pose> is tilted (roll {roll:g}, pitch {pitch:g}); only upright shapes are read")
        return (x, y, z, yaw)

    def positive(self, parent: ET.Element, tag: str, where: str) -> float:
        el = parent.find(tag)
        if el is None:
            raise self.fail(where, f"<{parent.tag}> has no <{tag}>")
        (v,) = self.numbers(el, 1, where)
        if v <= 0:
            raise self.fail(where, f"<{tag}> must be > 0, got {v:g}")
        return v


def _compose(a: tuple[float, float, float, float], b: tuple[float, float, float, float]):
    """Pose ``b`` (in frame ``a``) in ``a``'s parent frame: yaw-only rotations."""
    c, s = math.cos(a[3]), math.sin(a[3])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2], a[3] + b[3])


def _is_true(text: str | None) -> bool:
    return (text or "").strip().lower() in ("1", "true")


def _color(link: ET.Element) -> tuple[float, float, float] | None:
    for tag in ("visual/material/diffuse", "visual/material/ambient"):
        el = link.find(tag)
        if el is not None:
            try:
                v = [float(t) for t in (el.text or "").split()]
            except ValueError:
                continue
            if len(v) >= 3 and all(0.0 <= x <= 1.0 for x in v[:3]):
                return (v[0], v[1], v[2])
    return None


def _model_shapes(rd: _Reader, model: ET.Element, parent_pose, name_prefix: str, state: dict) -> list[WorldShape]:
    name = name_prefix + (model.get("name") or "?")
    where = f"model {name!r}"
    if model.find("include") is not None:
        raise rd.fail(where, "<include> cannot be resolved without Gazebo's model path; inline the model")
    pose = rd.pose(model, where)
    if name in state:
        sp = state[name]
        if max(abs(sp[0] - pose[0]), abs(sp[1] - pose[1]), abs(sp[2] - pose[2]),
               abs(math.remainder(sp[3] - pose[3], 2 * math.pi))) > _TOL:
            raise rd.fail(where, f"its <state> pose ({' '.join(f'{v:g}' for v in sp)}) differs from its <pose> "
                                 f"({' '.join(f'{v:g}' for v in pose)})")
    world_pose = _compose(parent_pose, pose)
    shapes: list[WorldShape] = []
    for i, sub in enumerate(model.findall("model")):
        shapes += _model_shapes(rd, sub, world_pose, name + "::", {})
    links = model.findall("link")
    ground = [c for link in links for c in link.findall("collision") if c.find("geometry/plane") is not None]
    if ground:  # the ground plane (the floor): nothing to import
        return shapes
    collisions = [(link, c) for link in links for c in link.findall("collision")]
    if collisions and not _is_true(model.findtext("static")):
        raise rd.fail(where, "is not static (<static> missing or 0): only static obstacles are imported")
    for link in links:
        lname = link.get("name") or "?"
        lpose = _compose(world_pose, rd.pose(link, f"{where} link {lname!r}"))
        color = _color(link)
        for col in link.findall("collision"):
            cwhere = f"{where} link {lname!r} collision {col.get('name') or '?'!r}"
            cx, cy, cz, cyaw = _compose(lpose, rd.pose(col, cwhere))
            geom = col.find("geometry")
            if geom is None or len(geom) == 0:
                raise rd.fail(cwhere, "has no <geometry>")
            g = geom[0]
            if g.tag == "cylinder":
                r, length = rd.positive(g, "radius", cwhere), rd.positive(g, "length", cwhere)
                z_min, z_max, kw = cz - length / 2, cz + length / 2, {"radius": r}
            elif g.tag == "box":
                el = g.find("size")
                if el is None:
                    raise rd.fail(cwhere, "<box> has no <size>")
                sx, sy, sz = rd.numbers(el, 3, cwhere)
                if min(sx, sy, sz) <= 0:
                    raise rd.fail(cwhere, f"<size> must be 3 numbers > 0, got {sx:g} {sy:g} {sz:g}")
                z_min, z_max, kw = cz - sz / 2, cz + sz / 2, {"size": (sx, sy)}
            else:
                raise rd.fail(cwhere, f"<{g.tag}> geometry is not supported (only cylinder and box; plane = ground)")
            if z_max <= _TOL:  # wholly below the ground plane: not an obstacle
                continue
            if z_min > 0.01:
                raise rd.fail(cwhere, f"floats {z_min:.3f} m above the ground; only shapes standing on the floor are read")
            shapes.append(WorldShape(name, g.tag, (cx, cy), z_min, z_max,
                                     yaw_deg=math.degrees(cyaw) if g.tag == "box" else 0.0, color=color, **kw))
    return shapes


def parse_world(text: str | bytes, source: str = "<world>") -> list[WorldShape]:
    """The static collision shapes of an SDF world given as text (see the module docstring)."""
    rd = _Reader(source)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        line, col = getattr(e, "position", (None, None))
        msg = str(e).split(":")[0]
        raise rd.fail("", f"not valid XML ({msg} at line {line}, column {col})") from None
    world = root if root.tag == "world" else root.find("world")
    if world is None:
        raise rd.fail("", f"no <world> element under <{root.tag}>")
    if world.find("include") is not None:
        inc = world.find("include")
        raise rd.fail(f"<include> {inc.findtext('uri', '?').strip()!r}",
                      "cannot be resolved without Gazebo's model path; inline the model")
    state = {}
    for st in world.findall("state"):
        for m in st.findall("model"):
            if m.find("pose") is not None:
                state[m.get("name") or "?"] = rd.pose(m, f"<state> model {m.get('name')!r}")
    shapes: list[WorldShape] = []
    for model in world.findall("model"):
        shapes += _model_shapes(rd, model, (0.0, 0.0, 0.0, 0.0), "", state)
    return shapes


def read_world(path: str | Path) -> list[WorldShape]:
    """The static collision shapes of the SDF ``.world`` file at ``path``; errors name the file."""
    p = Path(path).expanduser()
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise WorldFileError(f"{p}: world file not found") from None
    except OSError as e:
        raise WorldFileError(f"{p}: cannot read: {e.strerror}") from None
    return parse_world(data, source=p.name)


def shape_obstacle(s: WorldShape, offset: Sequence[float] = (0.0, 0.0)) -> dict:
    """A layout obstacle node (``bin`` for a cylinder, ``box``) of a shape, shifted by ``offset``."""
    c = [round(s.xy[0] + offset[0], 6), round(s.xy[1] + offset[1], 6)]
    node: dict[str, Any] = {"center": c, "height": round(s.z_max, 6)}
    if s.color is not None:
        node["color"] = list(s.color)
    if s.kind == "cylinder":
        return {"kind": "bin", "radius": s.radius, **node}
    return {"kind": "box", "size": list(s.size), "yaw_deg": s.yaw_deg, **node}


# ------------------------------------------------------------------------------------- BARN data


@functools.lru_cache(maxsize=1)
def _npz() -> dict:
    if not NPZ.is_file():
        raise LayoutError(f"{NPZ}: the BARN data file is missing (it ships with the package)")
    with np.load(NPZ) as d:
        return {k: d[k] for k in d.files}


def barn_centres(world: int) -> np.ndarray:
    """(N, 2) float64 cylinder centres of BARN world ``world`` (0-249), Gazebo frame."""
    return np.asarray(_npz()[f"world_{check_world(world)}"], dtype=np.float64)


def barn_reference_path(world: int) -> np.ndarray:
    """The benchmark's reference path of ``world`` in the Gazebo frame: start, the ``path_K`` cells
    converted as its run.py does, goal (M + 2, 2)."""
    cells = np.asarray(_npz()[f"path_{check_world(world)}"], dtype=np.float64)
    xy = np.stack([cells[:, 0] * BARN_CELL - BARN_RADIUS - BARN_COLUMNS * BARN_CELL,
                   cells[:, 1] * BARN_CELL + BARN_RADIUS + 5.0], axis=1)
    return np.vstack([BARN_START[:2], xy, BARN_GOAL])


def polyline_length(xy) -> float:
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def check_world(world: Any) -> int:
    if isinstance(world, bool) or not isinstance(world, (int, np.integer)) or not 0 <= int(world) < NUM_WORLDS:
        raise LayoutError(f"world: expected an integer in 0..{NUM_WORLDS - 1} (the committed BARN worlds; "
                          f"run others with env.world_file=<path>), got {world!r}")
    return int(world)


def is_boundary(xy) -> np.ndarray:
    """(N,) bool: the cylinder is one of BARN's boundary walls (column 0 or 29, or row 0)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    col = (xy[:, 0] - BARN_X0) / BARN_CELL
    row = (xy[:, 1] - BARN_Y0) / BARN_CELL
    return (np.abs(col) < 1e-3) | (np.abs(col - (BARN_COLUMNS - 1)) < 1e-3) | (np.abs(row) < 1e-3)


def _world_number(path: Path) -> int | None:
    m = re.fullmatch(r"world_(\d+)", path.stem)
    return int(m.group(1)) if m else None


@functools.lru_cache(maxsize=8)
def _file_shapes(path: str, mtime_ns: int, size: int) -> tuple[WorldShape, ...]:
    return tuple(read_world(path))


def barn_layout(
    world: int | None = 0,
    world_file: str | None = None,
    mapped: bool = True,
    offset: Sequence[float] = (5.5, 0.0),
    room_size: Sequence[float] = (6.5, 14.5),
    wall_height: float = 1.0,
    start: Sequence[float] = BARN_START,
    goal: Sequence[float] = BARN_GOAL,
    overhead_cameras: Sequence[dict] = (),
) -> Layout:
    """Hydra ``env.generator`` target of ``env=barn`` / ``env=barn_unmapped``: BARN world ``world``
    from the committed data, or the course of any BARN-format ``world_file`` (then ``world`` must
    be the file's number if it is named ``world_<N>.world``: the env's name, ``barn_<world>``, tells
    worlds apart in records). ``start`` / ``goal`` are in the Gazebo frame, ``offset`` maps it to
    the room's, ``overhead_cameras`` are layout camera nodes in the room's frame."""
    off = tuple(float(v) for v in offset)
    if len(off) != 2:
        raise LayoutError(f"offset: expected [dx, dy], got {list(offset)!r}")
    if world_file is not None and str(world_file).strip():
        p = Path(str(world_file)).expanduser()
        number = _world_number(p)
        if number is not None and world is not None and number != world:
            raise LayoutError(f"{p.name}: env.world={world} but the file is world {number}; set env.world={number} "
                              f"(the env's name, barn_<world>, tells worlds apart in records)")
        try:
            st = p.stat()
        except OSError:
            raise WorldFileError(f"{p}: world file not found") from None
        shapes = list(_file_shapes(str(p.resolve()), st.st_mtime_ns, st.st_size))
        if not shapes:
            raise WorldFileError(f"{p.name}: no static cylinder or box to import")
        source, reference = p.name, None
        nodes = [shape_obstacle(s, off) for s in shapes]
        centres = np.array([s.xy for s in shapes], dtype=np.float64)
        round_ = np.array([s.kind == "cylinder" for s in shapes])
    else:
        w = check_world(world)
        centres = barn_centres(w)
        source = f"barn world {w}"
        reference = barn_reference_path(w)
        walls = is_boundary(centres)
        nodes = [{"kind": "bin", "center": [round(x + off[0], 6), round(y + off[1], 6)], "radius": BARN_RADIUS,
                  "height": BARN_HEIGHT, "color": list(BARN_WALL_COLOR if wall else BARN_FIELD_COLOR)}
                 for (x, y), wall in zip(centres, walls)]
        round_ = np.ones(len(centres), dtype=bool)
    boundary = is_boundary(centres) & round_
    furniture = nodes if mapped else [n for n, b in zip(nodes, boundary) if b]
    post = [] if mapped else [n for n, b in zip(nodes, boundary) if not b]
    sx, sy, syaw = (float(v) for v in start)
    node = {
        "name": f"barn_{world}",
        "room": {"size": [float(v) for v in room_size], "wall_height": float(wall_height), "wall_thickness": 0.1},
        "furniture": furniture,
        "post_map_obstacles": {"fixed": post, "mass": 0.0, "random": {"count": 0}},
        "paths": [{"start": [sx + off[0], sy + off[1], syaw],
                   "goal": [float(goal[0]) + off[0], float(goal[1]) + off[1]]}],
        "overhead_cameras": [dict(c) for c in overhead_cameras] or None,
    }
    if node["overhead_cameras"] is None:
        node.pop("overhead_cameras")
    layout = parse_layout(node, source=source)
    ref = None if reference is None else tuple((float(x + off[0]), float(y + off[1])) for x, y in reference)
    from dataclasses import replace

    return replace(layout, benchmark=BenchmarkCourse(name="barn", reference_path=ref, v_ref=BARN_V_MAX,
                                                     offset=off))
