"""The onboard BEV as a local planner's costmap (beyond the paper; used by odg/control/mppi.py).

Two body-frame rasters on the BEV's cells, each with a one-cell ring around the grid so that a
lookup off the grid reads the ring (clamped indices):

* ``cell_cost``: what standing in a cell costs: ``w_collision`` in an OBSTACLE cell (the BEV
  inflates obstacles by robot radius + margin, so the robot centre there means its footprint
  overlaps an obstacle), ``w_clearance * exp(-clearance_decay * d)`` in the other cells (d: the
  distance to the nearest OBSTACLE cell), plus ``w_unknown`` in an UNKNOWN cell; the ring reads
  ``w_unknown``.
* ``goal_dist``: the obstacle-aware distance (m) from each cell to a goal point: the geodesic
  (8-connected, scikit-image's :class:`~skimage.graph.MCP_Geometric`) distance to the goal's cell
  on the grid, where crossing a cell costs its size times 1 (FREE), ``unknown_factor`` (UNKNOWN)
  or ``obstacle_factor`` (OBSTACLE: finite, so the field exists even when the robot or the goal
  stands in an inflated cell), times ``1 + inflation_factor * exp(-clearance_decay * d)`` outside
  obstacles (Nav2's inflation layer: the cheapest way round an obstacle keeps some distance). A goal beyond the grid is replaced by the point where the straight
  line from the robot to it leaves the grid, and the straight-line rest is added (the local
  costmap critics of Nav2's DWB work the same way: a wavefront from the goal on the local grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from odg.mapping.bev import OBSTACLE, UNKNOWN, BEVGrid


@dataclass
class BEVCostmap:
    cell_cost: np.ndarray  # (rows + 2, cols + 2) float32
    goal_dist: np.ndarray  # (rows + 2, cols + 2) float32, metres
    origin_xy: tuple[float, float]  # body-frame corner of padded cell (0, 0)
    resolution: float

    def index(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) of body-frame points ``xy`` (..., 2), clamped onto the padded grid."""
        rows, cols = self.cell_cost.shape
        c = np.clip(np.floor((xy[..., 0] - self.origin_xy[0]) / self.resolution), 0, cols - 1).astype(np.int64)
        r = np.clip(np.floor((xy[..., 1] - self.origin_xy[1]) / self.resolution), 0, rows - 1).astype(np.int64)
        return r, c


def goal_on_grid(goal_xy, extent: tuple[float, float, float, float], margin: float) -> np.ndarray:
    """``goal_xy`` if it lies inside ``extent = (xmin, xmax, ymin, ymax)`` shrunk by ``margin``,
    else where the segment from the origin (inside the grid) to it leaves that box."""
    g = np.asarray(goal_xy, dtype=np.float64)
    lo = np.array([extent[0], extent[2]]) + margin
    hi = np.array([extent[1], extent[3]]) - margin
    if np.all(g >= lo) and np.all(g <= hi):
        return g
    t = 1.0
    for k in range(2):
        if g[k] > hi[k]:
            t = min(t, hi[k] / g[k])
        elif g[k] < lo[k]:
            t = min(t, lo[k] / g[k])
    return g * max(t, 0.0)


def bev_costmap(bev: BEVGrid, goal_xy, w_collision: float = 100.0, w_clearance: float = 0.5,
                clearance_decay: float = 10.0, w_unknown: float = 0.05, unknown_factor: float = 1.0,
                obstacle_factor: float = 50.0, inflation_factor: float = 0.0) -> BEVCostmap:
    """The costmap of ``bev`` toward body-frame ``goal_xy`` (module doc)."""
    from skimage.graph import MCP_Geometric

    states, res = bev.states, float(bev.resolution)
    obst, unknown = states == OBSTACLE, states == UNKNOWN
    cost = np.where(unknown, w_unknown, 0.0).astype(np.float32)
    near = np.zeros(states.shape)  # exp(-clearance_decay * d) outside obstacles
    if obst.any():
        d = cv2.distanceTransform((~obst).astype(np.uint8), cv2.DIST_L2, 3) * res
        near = np.where(obst, 0.0, np.exp(-clearance_decay * d))
        cost += (w_clearance * near).astype(np.float32)
        cost[obst] = w_collision
    target = goal_on_grid(goal_xy, bev.extent, 0.5 * res)
    rows, cols = states.shape
    tc = int(np.clip(np.floor((target[0] - bev.origin_xy[0]) / res), 0, cols - 1))
    tr = int(np.clip(np.floor((target[1] - bev.origin_xy[1]) / res), 0, rows - 1))
    step = np.where(obst, obstacle_factor, np.where(unknown, unknown_factor, 1.0)) * (1.0 + inflation_factor * near)
    dist, _ = MCP_Geometric(step, fully_connected=True).find_costs([(tr, tc)])
    rest = float(np.hypot(*(np.asarray(goal_xy, dtype=np.float64) - target)))
    goal_dist = (dist * res + rest).astype(np.float32)
    ox, oy = bev.origin_xy
    return BEVCostmap(np.pad(cost, 1, constant_values=w_unknown), np.pad(goal_dist, 1, mode="edge"),
                      (ox - res, oy - res), res)
