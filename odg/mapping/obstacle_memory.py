"""Obstacle memory for the onboard BEV (beyond the paper): past frames registered by odometry.

The paper's traversability map (§3.3.2) is per frame: an obstacle that leaves the 70° field of
view, or comes closer than the depth gate, reads UNKNOWN at once, and Eq. 7 admits unknown
headings. On our randobs runs that is the largest cause of collisions (``runners/collisions.py``:
the selector swings back onto an obstacle it has just passed). This memory keeps, in the
odometry frame, when each cell was last seen as an obstacle point and as floor (Nav2's obstacle
layer: marking, and clearing where the floor is seen again), and renders it back into the
current body-frame BEV, so the selector sees what the robot saw in the last ``memory_s``
seconds:

* remembered obstacle: last seen as obstacle within ``memory_s`` and not seen as floor since;
* remembered floor: seen as floor within ``memory_s``;
* the current frame wins where it observes a cell; remembered obstacles are then inflated by the
  same ``robot_radius + margin`` as §3.3.2's BEV (:func:`odg.mapping.bev.three_state`);
* ``static_map`` (Nav2's static layer in the local costmap): the overhead map's OCCUPIED cells,
  looked up at each BEV cell through the odometry pose, are obstacles too, and no floor seen
  clears them. The onboard camera sees the floor under a table whose top the overhead camera
  saw; without this layer a selector may steer under the tabletop, where the planner, which
  plans on the overhead map, can no longer plan from;
* ``movers`` (:mod:`odg.mapping.mover_tracking`): obstacle points where the floor was seen within
  the tracker's ``floor_window_s`` are dynamic; they are clustered and tracked, and the discs a
  confirmed mover will sweep over the tracker's horizon at constant velocity are obstacles in the
  BEV. ``tracks`` holds the live tracks, ``dynamic_xy`` this frame's dynamic points.
* ``hidden``: the BEV also carries ``hidden_xy``, the remembered obstacle cells this frame does
  not observe (out of the 70° view, occluded or inside the depth gate) that lie off the overhead
  map's obstacles: what could be a person who was seen standing and walks on out of view. Where
  the BEV lists tall points (``mapper.bev.tall_m``), these are the cells seen tall within
  ``hidden_s`` (default ``memory_s``; at any range) and not seen as floor since; otherwise every
  remembered obstacle. A person timed to meet the robot approaches on a constant bearing, and
  on the people envs that bearing is outside the view (docs/safety.md);
  :meth:`odg.control.execution.Execution.cautious` slows the robot near such cells, so the
  crossing misses it and the person walks into view. Such a person has crossed within a few
  seconds of leaving the view, so ``hidden_s`` bounds how long one sighting keeps the robot
  cautious. The onboard camera sees tall_m up only from ~2 m on, so a person first seen tall
  from afar, then seen standing from closer, would lose the tall mark ``hidden_s`` after the far
  sighting; with ``tall_renew`` a cell still seen tall (within ``hidden_s``, no floor since) that
  this frame observes as an obstacle is tall again from now: the mark then lasts ``hidden_s``
  past the last sighting of the obstacle, at any range. With ``hidden_max_m``, a connected group
  of such cells whose bounding box has a diagonal longer than this is not a person: a wall or a
  piece of furniture that a pose or calibration error has shifted off M's structure (under
  realistic sensors the walls the robot passes show as hidden tall cells 0.3-0.5 m off M).
  ``structure_m`` (default: two cells, 0.1 m) is how near M's walls and furniture a hidden cell
  counts as theirs, not a person's. Where the BEV also lists the cells the image's upper edge
  cuts off and those whose top it shows below tall_m (``mapper.bev.clip_rows``), a cell cut off
  within ``hidden_s`` and not floor since is a candidate too unless it was ever seen low since
  the floor was last seen there: a person first seen from within ~2 m, where the camera cannot
  tell them from a box, may be one (docs/safety.md: half the eval contacts).

The memory grid is a fixed square of ``size_m`` centred at the start pose (observations beyond
it are dropped), at the BEV's resolution. Numpy, and OpenCV for the one dilation of M.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import cv2
import numpy as np

from odg.mapping.bev import BEVGrid, three_state
from odg.mapping.grid import FREE, OCCUPIED, OccupancyGrid, near_cells
from odg.mapping.mover_tracking import MoverTracker, Track


class ObstacleMemory:
    def __init__(self, memory_s: float = 10.0, size_m: float = 30.0, margin: float = 0.05,
                 static_map: bool = False, movers: Mapping | MoverTracker | None = None,
                 hidden: bool = False, hidden_s: float | None = None, tall_renew: bool = False,
                 hidden_max_m: float | None = None, structure_m: float | None = None) -> None:
        if not memory_s > 0 or not size_m > 0:
            raise ValueError(f"memory_s and size_m must be > 0, got {memory_s}, {size_m}")
        self.memory_s, self.size_m, self.margin = float(memory_s), float(size_m), float(margin)
        self.static_map, self.hidden = bool(static_map), bool(hidden)
        if hidden_s is not None and not hidden_s > 0:
            raise ValueError(f"memory.hidden_s must be > 0 (or null), got {hidden_s}")
        self.hidden_s = self.memory_s if hidden_s is None else float(hidden_s)
        self.tall_renew = bool(tall_renew)
        if hidden_max_m is not None and not hidden_max_m > 0:
            raise ValueError(f"memory.hidden_max_m must be > 0 (or null), got {hidden_max_m}")
        self.hidden_max_m = None if hidden_max_m is None else float(hidden_max_m)
        if structure_m is not None and not structure_m >= 0:
            raise ValueError(f"memory.structure_m must be >= 0 (or null), got {structure_m}")
        self.structure_m = None if structure_m is None else float(structure_m)
        if movers is not None and not isinstance(movers, MoverTracker):
            movers = MoverTracker(**dict(movers))
        self.movers: MoverTracker | None = movers
        self.dynamic_xy = self._appeared = np.zeros((0, 2))
        self._obst_t = self._free_t = None
        self._static: OccupancyGrid | None = None
        self._near: dict[tuple[str, int], np.ndarray] = {}  # M's masks dilated by _near_map, per kind and reach

    def set_map(self, grid: OccupancyGrid | None) -> None:
        """The overhead map M: ``static_map`` writes its OCCUPIED cells into every BEV, and the
        mover detection ignores dynamic points next to them."""
        self._static = grid
        self._near = {}

    def reset(self, start_pose, resolution: float = 0.05) -> None:
        self.resolution = float(resolution)
        n = int(math.ceil(self.size_m / self.resolution))
        self._n = n
        self._origin = np.asarray(start_pose[:2], dtype=np.float64) - n * self.resolution / 2
        self._obst_t = np.full((n, n), -np.inf, dtype=np.float64)
        self._tall_t = np.full((n, n), -np.inf, dtype=np.float64)
        self._clip_t = np.full((n, n), -np.inf, dtype=np.float64)
        self._low_t = np.full((n, n), -np.inf, dtype=np.float64)
        self._free_t = np.full((n, n), -np.inf, dtype=np.float64)
        if self.movers is not None:
            self.movers.reset()
        self.dynamic_xy = self._appeared = np.zeros((0, 2))

    def _index(self, bx: np.ndarray, by: np.ndarray, pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        wx, wy = _to_world(pose, bx, by)
        col = np.floor((wx - self._origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((wy - self._origin[1]) / self.resolution).astype(np.int64)
        ok = (row >= 0) & (row < self._n) & (col >= 0) & (col < self._n)
        return row, col, ok

    def update(self, bev: BEVGrid, pose, t_s: float, robot_radius: float) -> BEVGrid:
        """Register ``bev`` (one frame, body frame) at odometry ``pose`` and time ``t_s``; return
        the BEV the selector should use: this frame plus what is remembered."""
        if bev.floor is None or bev.obstacle_raw is None:
            raise ValueError("the BEV carries no raw layers (floor, obstacle_raw); use odg.mapping.bev")
        if self._obst_t is None or abs(bev.resolution - self.resolution) > 1e-12:
            self.reset(pose, bev.resolution)
        bx, by = bev.cell_centres()
        row, col, ok = self._index(bx, by, pose)
        cur_obst, cur_floor = bev.obstacle_raw, bev.floor & ~bev.obstacle_raw
        m = ok & cur_obst
        if self.movers is not None:
            self._track(row[m], col[m], t_s)
        self._obst_t[row[m], col[m]] = t_s
        if self.hidden and self.tall_renew and bev.tall_xy is not None:
            rr, cc = row[m], col[m]  # this frame's obstacle cells
            still = (self._tall_t[rr, cc] >= t_s - self.hidden_s) & (self._tall_t[rr, cc] > self._free_t[rr, cc])
            self._tall_t[rr[still], cc[still]] = t_s
        if self.hidden and bev.tall_xy is not None and len(bev.tall_xy):
            tr, tc, tok = self._index(bev.tall_xy[:, 0], bev.tall_xy[:, 1], pose)
            self._tall_t[tr[tok], tc[tok]] = t_s
        if self.hidden and bev.clipped_xy is not None:
            for xy, times in ((bev.clipped_xy, self._clip_t), (bev.low_xy, self._low_t)):
                tr, tc, tok = self._index(xy[:, 0], xy[:, 1], pose)
                times[tr[tok], tc[tok]] = t_s
        m = ok & cur_floor
        self._free_t[row[m], col[m]] = t_s  # clearing: the floor is seen there now
        r, c = np.where(ok, row, 0), np.where(ok, col, 0)
        ot, ft = self._obst_t[r, c], self._free_t[r, c]
        fresh = t_s - self.memory_s
        mem_obst = ok & (ot >= fresh) & (ot > ft)
        mem_floor = ok & (ft >= fresh) & ~mem_obst
        seen = cur_obst | cur_floor
        obst = cur_obst | (mem_obst & ~seen)
        floor = cur_floor | (mem_floor & ~seen)
        if self.static_map and self._static is not None:
            obst = obst | self._static_cells(bx, by, pose)
        if self.movers is not None:
            obst = obst | self._predicted_cells(bx, by, pose, t_s)
        states = three_state(floor, obst, robot_radius + self.margin, bev.resolution)
        return BEVGrid(states=states, resolution=bev.resolution, origin_xy=bev.origin_xy, floor=floor,
                       obstacle_raw=obst, seen_floor=cur_floor, seen_obstacle=cur_obst,
                       movers_xy=None if self.movers is None else self._movers_body(pose, t_s),
                       appeared_xy=None if self.movers is None else _to_body(pose, self._appeared),
                       tall_xy=bev.tall_xy,
                       hidden_xy=self._hidden_body(self._candidates(mem_obst, ok, r, c, ft, t_s, bev) & ~seen,
                                                   bx, by, pose) if self.hidden else None)

    def _candidates(self, mem_obst, ok, r, c, ft, t_s: float, bev: BEVGrid) -> np.ndarray:
        """BEV cells that may hold a person: seen tall within ``hidden_s`` and not floor since,
        or cut off by the view's upper edge within ``hidden_s``, not floor since and never seen
        low since the floor; where the BEV lists no tall points, every remembered obstacle."""
        if bev.tall_xy is None:
            return mem_obst
        tt = self._tall_t[r, c]
        cand = ok & (tt >= t_s - self.hidden_s) & (tt > ft)
        if bev.clipped_xy is not None:
            ct = self._clip_t[r, c]
            cand |= ok & (ct >= t_s - self.hidden_s) & (ct > ft) & ~(self._low_t[r, c] > ft)
        return cand

    def _hidden_body(self, cells: np.ndarray, bx: np.ndarray, by: np.ndarray, pose) -> np.ndarray:
        """Body-frame centres (K, 2) of the remembered, unobserved obstacle ``cells`` that lie off
        M's walls and furniture (:meth:`_near_map`; all of them without a map)."""
        if self._static is not None and cells.any():
            reach = 2 if self.structure_m is None else int(math.ceil(self.structure_m / self._static.resolution - 1e-9))
            off = cells.copy()
            off[cells] = ~self._near_map("structure", np.stack(_to_world(pose, bx[cells], by[cells]), axis=-1), reach)
            if self.hidden_max_m is not None:
                off &= _compact(off, self.hidden_max_m / self.resolution)
            cells = off
        return np.stack([bx[cells], by[cells]], axis=-1)

    def _static_cells(self, bx: np.ndarray, by: np.ndarray, pose) -> np.ndarray:
        """BEV cells (body-frame centres ``bx, by``) whose world point is OCCUPIED in M."""
        return _lookup(self._static.grid == OCCUPIED, self._static, np.stack(_to_world(pose, bx, by), axis=-1))

    @property
    def tracks(self) -> list[Track]:
        return [] if self.movers is None else self.movers.tracks

    def _track(self, rows: np.ndarray, cols: np.ndarray, t_s: float) -> None:
        """Dynamic cells of this frame's obstacle points (floor seen there within the window and
        after the cell last held an obstacle; with ``quiet_s``, no obstacle there in the ``quiet_s``
        before either: not an edge that flickers) -> the tracker."""
        ft, ot = self._free_t[rows, cols], self._obst_t[rows, cols]
        quiet = ft > ot if self.movers.quiet_s is None else (ft > ot) & (ot < t_s - self.movers.quiet_s)
        dyn = quiet & (ft >= t_s - self.movers.floor_window_s)
        # appeared on floor seen within the memory: in a static scene nothing does, so the
        # replanner (skip_dynamic) leaves these out of M
        app = quiet & (ft >= t_s - self.memory_s)
        self._appeared = self._centres(rows[app], cols[app])
        xy = self._centres(rows[dyn], cols[dyn])
        if self._static is not None and len(xy):  # the foot of a wall the map holds is not a person
            xy = xy[~self._near_map("occupied", xy)]
        self.dynamic_xy = xy
        self.movers.update(self.dynamic_xy, t_s)

    def _centres(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """World centres (K, 2) of memory cells."""
        return self._origin + (np.stack([cols, rows], axis=-1) + 0.5) * self.resolution

    def _near_map(self, kind: str, xy: np.ndarray, cells: int = 2) -> np.ndarray:
        """Whether each world point lies within ``cells`` cells of M's ``kind`` cells:
        ``"occupied"`` (its OCCUPIED cells; False off M), or ``"structure"`` (every cell not FREE,
        True off M: the room's walls, which the overhead camera sees edge-on and M holds as
        UNKNOWN, and its furniture, are not people). Each dilation is made once per map."""
        if (kind, cells) not in self._near:
            solid = self._static.grid == OCCUPIED if kind == "occupied" else self._static.grid != FREE
            self._near[kind, cells] = near_cells(solid, cells)
        return _lookup(self._near[kind, cells], self._static, xy, outside=kind == "structure")

    def _predicted_cells(self, bx: np.ndarray, by: np.ndarray, pose, t_s: float) -> np.ndarray:
        """BEV cells (body-frame centres) inside a disc a mover will sweep over the horizon."""
        out = np.zeros(bx.shape, dtype=bool)
        for centres, radius in self.movers.predicted_centres(t_s):
            for x, y in _to_body(pose, centres):
                out |= (bx - x) ** 2 + (by - y) ** 2 <= radius**2
        return out

    def _movers_body(self, pose, t_s: float) -> np.ndarray:
        """Body-frame positions (K, 2) of the confirmed movers now (constant velocity since seen)."""
        now = [tr.xy + tr.v * (t_s - tr.last_t) for tr in self.movers.movers()]
        return _to_body(pose, np.asarray(now).reshape(-1, 2))


def _compact(mask: np.ndarray, max_cells: float, link: int = 3) -> np.ndarray:
    """The True cells of ``mask`` whose group (cells within ``link`` cells of each other chain
    into one: a wall seen in fragments is one group) has a bounding box no longer than
    ``max_cells`` cells on its diagonal (OpenCV's dilation and connected components)."""
    k = np.ones((2 * link + 1, 2 * link + 1), np.uint8)
    grown = cv2.dilate(mask.astype(np.uint8), k)
    _, labels, stats, _ = cv2.connectedComponentsWithStats(grown, connectivity=8)
    w = np.maximum(stats[:, cv2.CC_STAT_WIDTH] - 2 * link, 1)
    h = np.maximum(stats[:, cv2.CC_STAT_HEIGHT] - 2 * link, 1)
    small = np.hypot(w, h) <= max_cells
    small[0] = False  # the background
    return small[labels] & mask


def _lookup(mask: np.ndarray, grid: OccupancyGrid, xy: np.ndarray, outside: bool = False) -> np.ndarray:
    """``mask`` (a raster of ``grid``'s shape) at world points ``xy`` (..., 2); ``outside`` off the grid."""
    row, col = grid.world_to_cell(np.asarray(xy, dtype=np.float64))
    inside = (row >= 0) & (row < grid.shape[0]) & (col >= 0) & (col < grid.shape[1])
    out = np.full(row.shape, outside, dtype=bool)
    out[inside] = mask[row[inside], col[inside]]
    return out


def _to_world(pose, bx: np.ndarray, by: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World (x, y) of body-frame points ``bx, by`` at ``pose``."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return pose[0] + c * bx - s * by, pose[1] + s * bx + c * by


def _to_body(pose, xy: np.ndarray) -> np.ndarray:
    """World points ``xy`` (K, 2) in the body frame of ``pose`` (as odg.planning.waypoints.body_xy,
    a layer above this one)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = np.asarray(xy, dtype=np.float64) - np.asarray(pose[:2], dtype=np.float64)
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=-1)
