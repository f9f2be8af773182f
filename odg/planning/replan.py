"""Replanning of the global path on onboard obstacle evidence (beyond the paper, which plans
once on the overhead map, §3.1, and leaves unmapped obstacles to the selector, §3.3.2).

A replanner is stateful and lives for one episode. The episode loop calls
``reset(grid, segmentation, goal_xy, planner, segmenter)`` once and then, every control cycle,
``observe(pose, bev, fallback, t_s)`` with the cycle's odometry pose, its BEV traversability grid
(None when nothing computed one) and whether the selector had to fall back (no admissible heading);
a returned :class:`~odg.planning.segment.Segmentation` is the new path, on which the loop resets
its :class:`~odg.planning.waypoints.ActiveWaypointTracker`. :class:`NoReplanner` (the paper) always
returns None, so the paper's loop follows its one plan. The interface is :class:`Replanner`.

:class:`OnboardReplanner`:

* every cycle, the BEV's obstacle cells are moved into M's world frame with the odometry pose
  and accumulated. ``marks="closing"`` (odg_replan, odg_plus, odg_plus_geo): the BEV's inflated
  obstacles, deflated to the closing of the observed points (:mod:`odg.mapping.bev_to_grid`),
  the remembered ones included, each BEV cell spread over the M cells it covers. Every frame's
  half-cell jitter adds to the union, so a box is marked 0.15-0.25 m larger than seen on each
  side facing the robot and a 0.6 m gap beside it closes (docs/safety.md counts it).
  ``marks="seen"``: only this frame's obstacle points, each at its cell centre, and marks cleared
  where the floor is seen again (Nav2's obstacle layer), so an obstacle is written at the size it
  was seen and a person's trail does not stay;
* progress is the arc length reached along the current plan (the waypoint tracker's monotone
  projection); a **stall** is ``stall_s`` seconds in which it grew by no more than
  ``min_progress_m``; **no heading** is a selector fallback in every cycle for ``no_heading_s``;
* on either (at most once per ``cooldown_s``), the accumulated cells (dilated by
  ``mark_radius_m``) are written into M as OCCUPIED and the same planner plans from the odometry
  position to the goal; the same segmenter segments the new path. If the robot stands within its
  radius of a marked cell (it stalled against it) the start would be lethal: the planner is then
  asked again with the cells within ``clear_start_m`` of the start cleared. When no path exists
  the old one is kept and the attempt is repeated after ``cooldown_s``;
* ``repeat_block_m`` (off by default): a stall that starts within ``repeat_block_m`` of where an
  earlier stall started means the new plan led back into the passage the robot could not pass
  (the planner admits a gap of twice the robot radius; the BEV asks for its margin on top, and
  sees what M does not). The current route's next ``block_len_m`` beyond ``clear_start_m`` is
  then closed in M for the rest of the episode (a one-cell-wide line, which the planner inflates
  by the robot radius), so the replan takes another way: a recovery that escalates only where
  one failed, unlike closing every gap the robot sees (``marks="closing"``);
* ``skip_dynamic`` (off by default; ``marks="seen"`` with a mover tracker): this frame's obstacle
  cells that appeared where the memory saw floor (:attr:`BEVGrid.appeared_xy`) are not marked:
  in a static scene nothing appears on seen floor. A person walking through a gap otherwise
  leaves a trail of marks that the robot, looking elsewhere, never clears, and the next replan
  goes round the far side.
* ``skip_tall`` (off by default; ``marks="seen"`` with ``mapper.bev.tall_m``): cells this frame
  sees an obstacle point at ``tall_m`` or higher in (:attr:`BEVGrid.tall_xy`: a standing person;
  the post-map boxes and bins are lower), off M's walls and furniture (two cells from any cell
  that is not FREE), and their 8 neighbours, are never marked from then on, and marks there are
  cleared. A person seen standing who then
  walks off out of view otherwise stays in M where they stood, and the next replan goes round
  the far side; a person who stays is still in the BEV, so the selector and the yield keep off
  them, and a second stall there closes the passage (``repeat_block_m``).
* ``blocked_ahead_m`` (off by default): a third trigger, **blocked**: the current route, from
  ``clear_start_m`` to ``clear_start_m + blocked_ahead_m`` past the robot's progress, passes within
  the robot radius of a marked cell (the planner's lethal zone: the route is no longer one the
  planner would draw). Nav2's behaviour tree replans on the same test (``IsPathValid``); without
  it the robot learns a route is blocked only from the stall, ``stall_s`` after its last
  progress, when the detour may no longer fit the time left.
* ``skip_structure`` (off by default; ``marks="seen"``): cells within two cells of M's walls and
  furniture (any cell not FREE) are not marked. M already holds those obstacles; a mark beside
  them, a cell off by the two rasters' half-cell jitter and dilated by ``mark_radius_m``, only
  narrows the passage beside them, which the planner's inflation then closes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import cv2
import numpy as np

from odg.errors import OdgError, PlanningError
from odg.mapping.bev import BEVGrid, inflation_kernel
from odg.mapping.bev_to_grid import bev_obstacle_cells, bev_seen_cells, cells_under
from odg.mapping.grid import FREE, OCCUPIED, OccupancyGrid, near_cells
from odg.planning.segment import Segmentation
from odg.planning.waypoints import ActiveWaypointTracker

_RING = np.mgrid[-1:2, -1:2].reshape(2, 1, 9)  # a cell and its 8 neighbours, as (row, col) offsets


def _outside(mask: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cells (rows, cols) where ``mask`` is False."""
    keep = ~mask[rows, cols]
    return rows[keep], cols[keep]


@dataclass(frozen=True)
class ReplanEvent:
    """One replanning attempt: when (sim ``t_s``), why (``stall`` | ``no_heading`` | ``blocked``),
    from where, how many onboard cells were marked in M so far, and the new path (None when
    planning failed, then ``error`` says why)."""

    t_s: float
    reason: str
    start_xy: tuple[float, float]
    marked_cells: int
    segmentation: Segmentation | None = None
    error: str = ""
    blocked_cells: int = 0  # cells of failed passages closed so far (repeat_block_m)

    @property
    def ok(self) -> bool:
        return self.segmentation is not None

    def to_dict(self) -> dict:
        d = {"t_s": float(self.t_s), "reason": self.reason, "ok": self.ok,
             "start": [float(v) for v in self.start_xy], "marked_cells": int(self.marked_cells),
             "error": self.error}
        if self.blocked_cells:
            d["blocked_cells"] = int(self.blocked_cells)
        if self.segmentation is not None:
            d["planned_path"] = self.segmentation.points.tolist()
            d["breakpoints"] = [int(b) for b in self.segmentation.breakpoints]
        return d


MARKS = ("closing", "seen")


class Replanner(Protocol):
    """The replanner stage (module docstring). ``needs_bev``: whether ``observe`` reads the BEV;
    ``events``: every replanning attempt of the episode, in order."""

    needs_bev: bool
    events: list[ReplanEvent]

    def reset(self, grid: OccupancyGrid, segmentation: Segmentation, goal_xy, planner: Callable,
              segmenter: Callable) -> None:
        ...

    def observe(self, pose, bev: BEVGrid | None, fallback: bool, t_s: float) -> Segmentation | None:
        ...

    def onboard_obstacles_xy(self) -> np.ndarray:
        ...


class NoReplanner:
    """The paper's behaviour: the path planned once on the overhead map is kept."""

    needs_bev = False

    def __init__(self) -> None:
        self.events: list[ReplanEvent] = []

    def reset(self, grid: OccupancyGrid, segmentation: Segmentation, goal_xy, planner: Callable,
              segmenter: Callable) -> None:
        self.events = []

    def observe(self, pose, bev: BEVGrid | None, fallback: bool, t_s: float) -> Segmentation | None:
        return None

    def onboard_obstacles_xy(self) -> np.ndarray:
        return np.zeros((0, 2))


class OnboardReplanner:
    """Stall / no-heading triggered replanning on M updated with onboard obstacles (module doc).
    ``robot_radius``: the robot's (``conf/robot``, by interpolation in ``conf/replanner``)."""

    needs_bev = True

    def __init__(
        self,
        stall_s: float = 6.0,
        min_progress_m: float = 0.3,
        no_heading_s: float = 2.0,
        cooldown_s: float = 4.0,
        mark_radius_m: float = 0.05,
        max_range_m: float | None = 3.0,
        clear_start_m: float = 0.3,
        *,
        robot_radius: float,
        bev_margin: float = 0.05,
        marks: str = "closing",
        repeat_block_m: float | None = None,
        block_len_m: float = 1.0,
        skip_dynamic: bool = False,
        skip_tall: bool = False,
        skip_structure: bool = False,
        blocked_ahead_m: float | None = None,
    ) -> None:
        for name, v in (("stall_s", stall_s), ("no_heading_s", no_heading_s)):
            if not v > 0:
                raise OdgError(f"replanner.{name} must be > 0, got {v}")
        for name, v in (("min_progress_m", min_progress_m), ("cooldown_s", cooldown_s),
                        ("mark_radius_m", mark_radius_m), ("clear_start_m", clear_start_m),
                        ("robot_radius", robot_radius), ("bev_margin", bev_margin)):
            if not v >= 0:
                raise OdgError(f"replanner.{name} must be >= 0, got {v}")
        if marks not in MARKS:
            raise OdgError(f"replanner.marks must be one of {', '.join(MARKS)}, got {marks!r}")
        if repeat_block_m is not None and not repeat_block_m > 0:
            raise OdgError(f"replanner.repeat_block_m must be > 0 (or null: off), got {repeat_block_m}")
        if blocked_ahead_m is not None and not blocked_ahead_m > 0:
            raise OdgError(f"replanner.blocked_ahead_m must be > 0 (or null: off), got {blocked_ahead_m}")
        if not block_len_m > 0:
            raise OdgError(f"replanner.block_len_m must be > 0, got {block_len_m}")
        if max_range_m is not None and not max_range_m > 0:
            raise OdgError(f"replanner.max_range_m must be > 0 (or null for the whole BEV), got {max_range_m}")
        self.stall_s = float(stall_s)
        self.min_progress_m = float(min_progress_m)
        self.no_heading_s = float(no_heading_s)
        self.cooldown_s = float(cooldown_s)
        self.mark_radius_m = float(mark_radius_m)
        self.max_range_m = None if max_range_m is None else float(max_range_m)
        self.clear_start_m = float(clear_start_m)
        self.deflate_m = float(robot_radius) + float(bev_margin)  # the BEV's own inflation
        self.marks = marks
        self.repeat_block_m = None if repeat_block_m is None else float(repeat_block_m)
        self.block_len_m = float(block_len_m)
        self.skip_dynamic = bool(skip_dynamic)
        self.skip_tall = bool(skip_tall)
        self.skip_structure = bool(skip_structure)
        self.blocked_ahead_m = None if blocked_ahead_m is None else float(blocked_ahead_m)
        self._robot_radius = float(robot_radius)
        self.events: list[ReplanEvent] = []
        self._grid: OccupancyGrid | None = None

    # ------------------------------------------------------------------ episode interface
    def reset(self, grid: OccupancyGrid, segmentation: Segmentation, goal_xy, planner: Callable,
              segmenter: Callable) -> None:
        self._grid = grid
        self._goal = np.asarray(goal_xy, dtype=np.float64)[:2]
        self._planner, self._segmenter = planner, segmenter
        self._marks = np.zeros(grid.shape, dtype=bool)
        self._blocked = np.zeros(grid.shape, dtype=bool)
        self._tall = np.zeros(grid.shape, dtype=bool)  # skip_tall: cells ever seen tall, and their neighbours
        self._near_structure: np.ndarray | None = None
        self.events = []
        self._last_attempt: float | None = None
        self._follow(segmentation)

    def observe(self, pose, bev: BEVGrid | None, fallback: bool, t_s: float) -> Segmentation | None:
        if self._grid is None:
            raise OdgError("replanner: observe() before reset()")
        pose = np.asarray(pose, dtype=np.float64)
        if bev is not None:
            self.mark(bev, pose)
        self._tracker.update(pose[:2])
        if self._ref_t is None or self._tracker.progress_m > self._ref_progress + self.min_progress_m:
            self._ref_t, self._ref_progress = t_s, self._tracker.progress_m
        if not fallback:
            self._fallback_since = None
        elif self._fallback_since is None:
            self._fallback_since = t_s
        reason = self.trigger(t_s)
        if reason is None:
            return None
        return self.replan(pose, reason, t_s)

    # ------------------------------------------------------------------ parts
    def trigger(self, t_s: float) -> str | None:
        """``stall``, ``no_heading``, ``blocked`` or None at sim time ``t_s`` (cooldown included)."""
        if self._last_attempt is not None and t_s - self._last_attempt < self.cooldown_s - 1e-9:
            return None
        if t_s - self._ref_t >= self.stall_s - 1e-9:
            return "stall"
        if self._fallback_since is not None and t_s - self._fallback_since >= self.no_heading_s - 1e-9:
            return "no_heading"
        if self.blocked_ahead_m is not None and self.route_blocked():
            return "blocked"
        return None

    def route_blocked(self) -> bool:
        """Whether the route ahead (``clear_start_m`` to ``clear_start_m + blocked_ahead_m`` past
        the progress) passes within the robot radius of a marked or closed cell."""
        if not (self._marks.any() or self._blocked.any()):
            return False
        row, col = self._route_cells(self.blocked_ahead_m or 0.0)
        if not len(row):
            return False
        k = int(np.ceil(self._robot_radius / self._grid.resolution))
        r0, r1 = max(int(row.min()) - k, 0), int(row.max()) + k + 1
        c0, c1 = max(int(col.min()) - k, 0), int(col.max()) + k + 1
        window = (self.updated_grid().grid[r0:r1, c0:c1] == OCCUPIED) & ~(self._grid.grid[r0:r1, c0:c1] == OCCUPIED)
        if not window.any():
            return False
        rr, cc = np.nonzero(window)
        # the planner's lethal test (odg.planning.global_planner.inflated_costmap): the clearance,
        # cell-centre distance less half a cell, below the robot radius
        d = np.hypot(rr[None, :] + r0 - row[:, None], cc[None, :] + c0 - col[:, None]) - 0.5
        return bool((d * self._grid.resolution < self._robot_radius).any())

    def mark(self, bev: BEVGrid, pose) -> int:
        """Accumulate the BEV's obstacle cells seen from ``pose``; returns how many cells it held."""
        if self.marks == "seen":
            return self._mark_seen(bev, pose)
        rows, cols = bev_obstacle_cells(bev, pose, self._grid, self.deflate_m, self.max_range_m)
        self._marks[rows, cols] = True
        return len(rows)

    def _mark_seen(self, bev: BEVGrid, pose) -> int:
        """``marks="seen"``: this frame's obstacle points at their cells, and clearing (Nav2's
        obstacle layer) of marks where this frame sees floor, except within one cell of this
        frame's own obstacle cells (the two rasters' half-cell jitter)."""
        (orow, ocol), (frow, fcol) = bev_seen_cells(bev, pose, self._grid, self.max_range_m)
        if self.skip_dynamic and bev.appeared_xy is not None and len(bev.appeared_xy) and len(orow):
            drow, dcol = cells_under(bev.appeared_xy[:, 0], bev.appeared_xy[:, 1], pose, self._grid)
            cols = self._marks.shape[1]
            keep = ~np.isin(orow * cols + ocol, drow * cols + dcol)
            orow, ocol = orow[keep], ocol[keep]
        if self.skip_tall:
            self._note_tall(bev, pose)
            orow, ocol = _outside(self._tall, orow, ocol)
        if self.skip_structure:
            orow, ocol = _outside(self._structure(), orow, ocol)
        if len(frow):
            near = np.zeros(self._marks.shape, dtype=np.uint8)
            near[orow, ocol] = 1
            near = cv2.dilate(near, np.ones((3, 3), np.uint8)).astype(bool)
            keep = near[frow, fcol]
            self._marks[frow[~keep], fcol[~keep]] = False
        self._marks[orow, ocol] = True
        return len(orow)

    def _note_tall(self, bev: BEVGrid, pose) -> None:
        """``skip_tall``: flag the cells under this frame's tall points (off M's structure: walls
        and furniture are tall too, and M holds them) and their 8 neighbours; clear marks there."""
        if bev.tall_xy is None or not len(bev.tall_xy):
            return
        under = cells_under(bev.tall_xy[:, 0], bev.tall_xy[:, 1], pose, self._grid)
        trow, tcol = _outside(self._structure(), *under)
        rows, cols = self._tall.shape
        ring_r = np.clip(trow[:, None] + _RING[0], 0, rows - 1)
        ring_c = np.clip(tcol[:, None] + _RING[1], 0, cols - 1)
        self._tall[ring_r, ring_c] = True
        self._marks[ring_r, ring_c] = False  # cells flagged before hold no mark: none is made there

    def _structure(self) -> np.ndarray:
        """M's cells that are not FREE (walls, which the overhead camera sees edge-on, and
        furniture) and those within two cells of them, made once per episode."""
        if self._near_structure is None:
            self._near_structure = near_cells(self._grid.grid != FREE, 2)  # as ObstacleMemory's "structure"
        return self._near_structure

    def updated_grid(self) -> OccupancyGrid:
        """M with the accumulated onboard cells (dilated by ``mark_radius_m``) OCCUPIED."""
        marks = self._marks
        if self.mark_radius_m > 0 and marks.any():
            k = inflation_kernel(self.mark_radius_m, self._grid.resolution)
            marks = cv2.dilate(marks.astype(np.uint8), k).astype(bool)
        marks = marks | self._blocked
        return OccupancyGrid(np.where(marks, OCCUPIED, self._grid.grid), self._grid.origin_xy,
                             self._grid.resolution)

    def onboard_obstacles_xy(self) -> np.ndarray:
        """World centres (K, 2) of the marked cells that M did not already hold as OCCUPIED."""
        rr, cc = np.nonzero(self._marks & (self._grid.grid != OCCUPIED))
        return self._grid.cell_to_world(rr, cc)

    def replan(self, pose, reason: str, t_s: float) -> Segmentation | None:
        """Plan on :meth:`updated_grid` from ``pose``; the new segmentation, or None (old kept)."""
        self._last_attempt = t_s
        start = np.asarray(pose, dtype=np.float64)[:2]
        if reason == "stall" and self.repeat_block_m is not None and any(
                e.reason == "stall" and np.hypot(*(start - e.start_xy)) <= self.repeat_block_m for e in self.events):
            self._block_ahead()
        grid = self.updated_grid()
        seg, err = None, ""
        try:
            try:
                path = self._planner(grid, start, self._goal)
            except PlanningError:
                if not self.clear_start_m > 0:
                    raise
                path = self._planner(grid, start, self._goal, clear_start_radius=self.clear_start_m)
            seg = self._segmenter(path.points)
        except PlanningError as e:
            err = str(e)
        self.events.append(ReplanEvent(float(t_s), reason, (float(start[0]), float(start[1])),
                                       int(self._marks.sum()), seg, err, int(self._blocked.sum())))
        if seg is not None:
            self._follow(seg, t_s)
        return seg

    def _block_ahead(self) -> None:
        """Close the current route from ``clear_start_m`` to ``clear_start_m + block_len_m`` past
        the robot's progress along it: its points every half cell, each cell and its 8 neighbours."""
        row, col = self._route_cells(self.block_len_m)
        if not len(row):
            return
        line = np.zeros(self._grid.shape, dtype=np.uint8)
        line[row, col] = 1
        self._blocked |= cv2.dilate(line, np.ones((3, 3), np.uint8)).astype(bool)

    def _route_cells(self, length_m: float) -> tuple[np.ndarray, np.ndarray]:
        """The cells (on the grid) of the current route from ``clear_start_m`` to ``clear_start_m +
        length_m`` past the robot's progress along it (to its end at most), a point every half cell."""
        tr = self._tracker
        lo = tr.progress_m + self.clear_start_m
        s = np.arange(lo, min(lo + length_m, float(tr.arc_m[-1])), self._grid.resolution / 2)
        xy = np.stack([np.interp(s, tr.arc_m, tr.points[:, 0]), np.interp(s, tr.arc_m, tr.points[:, 1])], axis=-1)
        row, col = self._grid.world_to_cell(xy)
        inside = (row >= 0) & (row < self._grid.shape[0]) & (col >= 0) & (col < self._grid.shape[1])
        return row[inside], col[inside]

    def _follow(self, seg: Segmentation, t_s: float | None = None) -> None:
        """Judge progress on ``seg`` from sim time ``t_s`` on (None: from the next observation)."""
        self._tracker = ActiveWaypointTracker(seg.points, seg.breakpoints)
        self._ref_t: float | None = t_s
        self._ref_progress = 0.0
        self._fallback_since: float | None = None
