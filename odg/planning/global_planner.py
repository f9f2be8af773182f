"""Grid-based global planner on the occupancy grid M (paper §3.1) and the true shortest path ℓ.

Cost model (Nav2 inflation layer, in units where a free cell costs 1 per metre). With ``d`` the
distance from a cell centre to the nearest lethal-source cell's edge (occupied cells, plus unknown
cells and the map border when ``unknown_is_lethal``), ``r`` the robot radius and ``R`` the
inflation radius::

    c(d) = inf                                    d <  r          (lethal: robot would touch)
    c(d) = 1 + w * exp(-k * (d - r))              r <= d < R      (inflation)
    c(d) = 1                                      d >= R

with ``k = cost_scaling`` (Nav2 ``cost_scaling_factor``, default 3.0 m^-1) and
``w = inflation_weight`` (default 4.0 ≈ Nav2's inscribed cost 252 x NavFn ``cost_factor`` 0.8 /
``neutral_cost`` 50). The minimum of ``∫ c ds`` is found with ``skimage.graph.MCP_Geometric``
(Dijkstra, 8-connected, diagonal steps weighted √2, step cost = length x mean of the two cells'
costs). The 8-connected cell path is then string-pulled: a run of path vertices is replaced by the
straight segment between its ends only if that segment crosses no lethal cell and its cost
``∫ c ds`` does not exceed the cost of the run, so the result is never more expensive than the
grid path and removes its 8-connected staircase (up to 8 % longer than Euclidean). The final
polyline is resampled at the grid resolution; its first and last points are exactly start and
goal.

:func:`shortest_path_length` gives the Euclidean-optimal geodesic length ℓ on a boolean
traversable raster (SPL's ℓ on the true scene): an 8-connected geodesic followed by pure
line-of-sight string pulling against the raster.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt
from skimage.graph import MCP_Geometric

from odg.errors import PlanningError
from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

_CHUNK = 64  # candidate shortcut ends tested per vectorised batch
_TOL = 1e-9


@dataclass
class PlannedPath:
    """Dense planned path ``points`` (N, 2) in planar metres (spacing <= grid resolution),
    its ``length_m`` and its cost ``∫ c ds`` (metres of free-space-equivalent travel)."""

    points: np.ndarray
    length_m: float
    cost: float


@dataclass
class Costmap:
    """Per-cell traversal cost per metre (``inf`` = lethal) and clearance ``d`` (m) of §module."""

    cost: np.ndarray
    clearance_m: np.ndarray


def inflated_costmap(
    grid: OccupancyGrid,
    robot_radius: float,
    inflation_radius: float = 0.45,
    cost_scaling: float = 3.0,
    inflation_weight: float = 4.0,
    unknown_is_lethal: bool = True,
) -> Costmap:
    """Nav2-like inflated cost raster of ``grid`` (formula in the module docstring); ``robot_radius``
    is the robot's (``conf/robot``): no body is assumed."""
    source = grid.grid == OCCUPIED
    if unknown_is_lethal:
        source = np.pad(source | (grid.grid == UNKNOWN), 1, constant_values=True)
        edt = distance_transform_edt(~source)[1:-1, 1:-1]
    elif source.any():
        edt = distance_transform_edt(~source)
    else:
        edt = np.full(grid.shape, np.inf)
    clearance = (edt - 0.5) * grid.resolution  # centre-to-centre minus half a cell: to the edge
    cost = np.ones(grid.shape, dtype=np.float64)
    band = (clearance >= robot_radius) & (clearance < inflation_radius)
    cost[band] += inflation_weight * np.exp(-cost_scaling * (clearance[band] - robot_radius))
    cost[clearance < robot_radius] = np.inf
    return Costmap(cost=cost, clearance_m=clearance)


# --------------------------------------------------------------------------- segment machinery
def _lookup(raster: np.ndarray, g: np.ndarray, outside: float) -> np.ndarray:
    """Values of ``raster`` at continuous grid coords ``g`` (..., 2) = (col, row); ``outside``
    off the raster."""
    c = np.floor(g[..., 0]).astype(np.int64)
    r = np.floor(g[..., 1]).astype(np.int64)
    rows, cols = raster.shape
    inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
    out = np.full(c.shape, outside, dtype=np.float64)
    out[inside] = raster[r[inside], c[inside]]
    return out


def _segment_costs(p: np.ndarray, qs: np.ndarray, cost: np.ndarray, step: float) -> np.ndarray:
    """``∫ c ds`` (in cells) of segments p -> qs[j], sampled every <= ``step`` cells; inf if a
    sample is lethal or off the raster."""
    d = qs - p
    length = np.hypot(d[:, 0], d[:, 1])
    n = int(np.ceil(length.max(initial=0.0) / step)) + 1
    t = np.linspace(0.0, 1.0, max(n, 2))
    samples = p + t[None, :, None] * d[:, None, :]
    vals = _lookup(cost, samples, np.inf)
    return vals.mean(axis=1) * length


def _string_pull(verts: np.ndarray, cost: np.ndarray, step: float, cost_aware: bool) -> np.ndarray:
    """Indices of the vertices kept by greedy string pulling of polyline ``verts`` (grid coords).

    From each anchor the segment to later vertices is extended until the first one that is
    blocked (or, ``cost_aware``, costs more than the path it replaces).
    """
    n = len(verts)
    if n <= 2:
        return np.arange(n)
    if cost_aware:
        seg = verts[1:] - verts[:-1]
        seg_len = np.hypot(seg[:, 0], seg[:, 1])
        cv = _lookup(cost, verts, np.inf)
        cum = np.concatenate([[0.0], np.cumsum(seg_len * 0.5 * (cv[1:] + cv[:-1]))])
    keep = [0]
    i = 0
    while i < n - 1:
        best = i + 1
        lo = i + 2
        while lo < n:
            js = np.arange(lo, min(n, lo + _CHUNK))
            c = _segment_costs(verts[i], verts[js], cost, step)
            ok = np.isfinite(c)
            if cost_aware:
                ok &= c <= (cum[js] - cum[i]) * (1 + 1e-9) + _TOL
            if ok.all():
                best = int(js[-1])
                lo = int(js[-1]) + 1
                continue
            first_bad = int(np.argmin(ok))
            if first_bad > 0:
                best = int(js[first_bad - 1])
            break
        keep.append(best)
        i = best
    return np.asarray(keep)


def _densify(poly: np.ndarray, spacing: float) -> np.ndarray:
    """Resample polyline ``poly`` (K, 2) keeping its vertices, steps <= ``spacing``."""
    out = [poly[:1]]
    for a, b in zip(poly[:-1], poly[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing - 1e-9)))
        t = np.arange(1, n + 1) / n
        out.append(a + t[:, None] * (b - a))
    return np.concatenate(out, axis=0)


def _polyline_length(p: np.ndarray) -> float:
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def _geodesic_cells(cost: np.ndarray, start_rc: tuple[int, int], goal_rc: tuple[int, int]) -> np.ndarray | None:
    """8-connected minimum-cost cell path (K, 2) as (row, col), or None if unreachable."""
    mcp = MCP_Geometric(cost, fully_connected=True)
    cum, _ = mcp.find_costs([start_rc], [goal_rc], find_all_ends=False)
    if not np.isfinite(cum[goal_rc]):
        return None
    return np.asarray(mcp.traceback(goal_rc), dtype=np.float64)


def _vertices(cells_rc: np.ndarray, start_g: np.ndarray, goal_g: np.ndarray) -> np.ndarray:
    """Polyline in grid coords: exact start, centres of the intermediate cells, exact goal."""
    centres = cells_rc[:, ::-1] + 0.5
    return np.concatenate([start_g[None], centres[1:-1], goal_g[None]], axis=0)


def _fmt(xy) -> str:
    return f"({float(xy[0]):.2f}, {float(xy[1]):.2f})"


# --------------------------------------------------------------------------- public API
def _near_window(grid: OccupancyGrid, rc: tuple[int, int], radius_m: float) -> tuple[slice, slice, np.ndarray]:
    """The (rows, cols) window of ``grid`` around cell ``rc`` holding every cell within
    ``radius_m`` of it, and each window cell's clearance from ``rc`` as :func:`inflated_costmap`
    measures it (centre-to-centre distance less half a cell, m)."""
    k = int(np.ceil(radius_m / grid.resolution)) + 1
    r0, c0 = max(0, rc[0] - k), max(0, rc[1] - k)
    rows, cols = slice(r0, rc[0] + k + 1), slice(c0, rc[1] + k + 1)
    rr, cc = np.indices(grid.grid[rows, cols].shape)
    return rows, cols, (np.hypot(rr + r0 - rc[0], cc + c0 - rc[1]) - 0.5) * grid.resolution


def _nearest_is_occupied(grid: OccupancyGrid, rc: tuple[int, int], radius_m: float) -> bool:
    """Whether an OCCUPIED cell lies within ``radius_m`` of cell ``rc`` (for error wording)."""
    rows, cols, d = _near_window(grid, rc, radius_m)
    return bool(((grid.grid[rows, cols] == OCCUPIED) & (d <= radius_m + 1e-9)).any())


def footprint_cleared(grid: OccupancyGrid, start_xy, robot_radius: float, unknown_is_lethal: bool = True) -> OccupancyGrid:
    """``grid`` with FREE where a lethal-source cell (OCCUPIED, and UNKNOWN when
    ``unknown_is_lethal``) would put ``start_xy`` inside its robot margin, by the costmap's own
    test from the start's cell (centre distance < radius + half a cell): the robot stands there,
    so on a map sensed with error such a cell is the error (Nav2's footprint clearing). A grid on
    which the start is already clear comes back as it is (the same object)."""
    r, c = grid.world_to_cell(np.asarray(start_xy, dtype=np.float64)[:2])
    rows, cols, d = _near_window(grid, (int(r), int(c)), robot_radius)
    win = grid.grid[rows, cols]
    source = (win == OCCUPIED) | ((win == UNKNOWN) if unknown_is_lethal else False)
    hit = source & (d < robot_radius)  # inflated_costmap's lethal test
    if not hit.any():
        return grid
    out = grid.grid.copy()
    out[rows, cols][hit] = FREE
    return OccupancyGrid(out, grid.origin_xy, grid.resolution)


def plan_path(
    grid: OccupancyGrid,
    start_xy,
    goal_xy,
    robot_radius: float,
    inflation_radius: float = 0.45,
    cost_scaling: float = 3.0,
    inflation_weight: float = 4.0,
    unknown_is_lethal: bool = True,
    clear_start_radius: float = 0.0,
    clear_footprint: bool = False,
) -> PlannedPath:
    """Minimum-cost collision-free path from ``start_xy`` to ``goal_xy`` on ``grid`` (§3.1).

    ``clear_start_radius`` (m) marks cells within that distance of the start FREE before costing
    (for an overhead frame that shows the robot itself); ``clear_footprint`` clears exactly the
    cells that would make the start lethal (:func:`footprint_cleared`; for a map sensed with
    error, once the true scene has shown the start free). Raises :class:`PlanningError` when start
    or goal is outside the map or in a lethal cell, or when the goal is unreachable.
    """
    start = np.asarray(start_xy, dtype=np.float64)[:2]
    goal = np.asarray(goal_xy, dtype=np.float64)[:2]
    for name, p in (("start", start), ("goal", goal)):
        if not grid.contains(p):
            x0, x1, y0, y1 = grid.extent
            raise PlanningError(
                f"{name} {_fmt(p)} is outside the map x∈[{x0:.2f}, {x1:.2f}], "
                f"y∈[{y0:.2f}, {y1:.2f}]; pick a point inside it"
            )
    if clear_start_radius > 0:
        cells = grid.cell_to_world(*np.indices(grid.shape))
        near = np.hypot(*(cells - start).transpose(2, 0, 1)) <= clear_start_radius
        grid = OccupancyGrid(np.where(near, 0, grid.grid), grid.origin_xy, grid.resolution)
    if clear_footprint:
        grid = footprint_cleared(grid, start, robot_radius, unknown_is_lethal)
    cm = inflated_costmap(grid, robot_radius, inflation_radius, cost_scaling, inflation_weight,
                          unknown_is_lethal)
    rc = {}
    for name, p in (("start", start), ("goal", goal)):
        r, c = grid.world_to_cell(p)
        rc[name] = (int(r), int(c))
        if not np.isfinite(cm.cost[rc[name]]):
            d = max(0.0, float(cm.clearance_m[rc[name]]))
            near_occ = _nearest_is_occupied(grid, rc[name], d + robot_radius)
            if unknown_is_lethal and not near_occ:
                raise PlanningError(
                    f"{name} {_fmt(p)} is within robot_radius {robot_radius:.2f} m of cells the overhead "
                    f"camera did not see (unknown, {d:.2f} m away; e.g. an occlusion shadow); move it, add "
                    f"an overhead camera, or set planner.unknown_is_lethal=false"
                )
            raise PlanningError(
                f"{name} {_fmt(p)} is inside an obstacle or its robot margin: nearest obstacle "
                f"{d:.2f} m < robot_radius {robot_radius:.2f} m; move it into free space"
            )
    cells = _geodesic_cells(cm.cost, rc["start"], rc["goal"])
    if cells is None:
        raise PlanningError(
            f"goal {_fmt(goal)} is unreachable from start {_fmt(start)} on the map "
            f"(robot_radius {robot_radius:.2f} m, unknown_is_lethal={unknown_is_lethal}); "
            "check the layout or the map"
        )
    res = grid.resolution
    origin = np.asarray(grid.origin_xy)
    start_g, goal_g = (start - origin) / res, (goal - origin) / res
    verts = _vertices(cells, start_g, goal_g)
    keep = _string_pull(verts, cm.cost, step=0.5, cost_aware=True)
    poly = verts[keep]
    total_cost = float(sum(_segment_costs(a, b[None], cm.cost, 0.5)[0] for a, b in zip(poly[:-1], poly[1:])))
    pts = _densify(poly * res + origin, res)
    pts[0], pts[-1] = start, goal
    return PlannedPath(points=pts, length_m=_polyline_length(pts), cost=total_cost * res)


def shortest_path_length(
    free_mask: np.ndarray,
    resolution: float,
    origin_xy,
    start,
    goal,
) -> float:
    """Euclidean-optimal geodesic length (m) from ``start`` to ``goal`` through ``True`` cells of
    ``free_mask`` (rows = y, cols = x, cell (0, 0) corner at ``origin_xy``).

    The robot radius must already be folded into ``free_mask`` (cells traversable by the centre).
    8-connected geodesic (MCP_Geometric) + line-of-sight string pulling (segments sampled every
    1/4 cell). Raises :class:`PlanningError` if start/goal is off the raster or not free, or the
    goal is unreachable.
    """
    free_mask = np.asarray(free_mask, dtype=bool)
    origin = np.asarray(origin_xy, dtype=np.float64)
    s = np.asarray(start, dtype=np.float64)[:2]
    g = np.asarray(goal, dtype=np.float64)[:2]
    s_g, g_g = (s - origin) / resolution, (g - origin) / resolution
    cost = np.where(free_mask, 1.0, np.inf)
    rc = {}
    for name, p, pg in (("start", s, s_g), ("goal", g, g_g)):
        r, c = int(np.floor(pg[1])), int(np.floor(pg[0]))
        if not (0 <= r < free_mask.shape[0] and 0 <= c < free_mask.shape[1]) or not free_mask[r, c]:
            raise PlanningError(f"{name} {_fmt(p)} is not in a traversable cell of the true scene; "
                                "move it into free space")
        rc[name] = (r, c)
    cells = _geodesic_cells(cost, rc["start"], rc["goal"])
    if cells is None:
        raise PlanningError(f"goal {_fmt(g)} is unreachable from start {_fmt(s)} on the true scene")
    verts = _vertices(cells, s_g, g_g)
    poly = verts[_string_pull(verts, cost, step=0.25, cost_aware=False)]
    return _polyline_length(poly) * resolution
