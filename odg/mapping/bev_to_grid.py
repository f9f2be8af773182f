"""Obstacle cells of the onboard BEV (§3.3.2, robot body frame) as cells of the overhead grid M
(§3.1, world frame), for writing onboard evidence into M (replanning, beyond the paper).

The BEV's OBSTACLE state is the obstacle points dilated by ``robot_radius + margin``
(:func:`odg.mapping.bev.traversability_bev`); the planner inflates M's OCCUPIED cells by the
robot radius again, so the BEV mask is first eroded with the same circular element
(``deflate_m``), which returns the morphological closing of the observed obstacle points: the
points themselves plus gaps narrower than the dilation diameter. The remaining cells are sampled
``n x n`` times each (``n = ceil(2 * bev_res / grid_res)``, sample spacing <= half a grid cell,
so a rotated BEV cell leaves no hole in M) and moved by the rigid transform of ``pose``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from odg.mapping.bev import OBSTACLE, BEVGrid, inflation_kernel
from odg.mapping.grid import OccupancyGrid


def bev_obstacle_cells(
    bev: BEVGrid,
    pose,
    grid: OccupancyGrid,
    deflate_m: float = 0.0,
    max_range_m: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Unique (rows, cols) of the cells of ``grid`` under the OBSTACLE cells of ``bev`` seen from
    ``pose = (x, y, yaw)`` (world frame); cells off ``grid`` and BEV cells whose centre lies
    farther than ``max_range_m`` from the robot centre are dropped."""
    mask = np.asarray(bev.states) == OBSTACLE
    if deflate_m > 0 and mask.any():
        # the default border of cv2.erode counts as set: a blob cut by the BEV edge keeps its cut side
        mask = cv2.erode(mask.astype(np.uint8), inflation_kernel(deflate_m, bev.resolution)).astype(bool)
    r, c = np.nonzero(mask)
    if len(r) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    res = bev.resolution
    ox, oy = bev.origin_xy
    if max_range_m is not None:
        near = np.hypot(ox + (c + 0.5) * res, oy + (r + 0.5) * res) <= max_range_m
        r, c = r[near], c[near]
    n = max(1, int(math.ceil(2.0 * res / grid.resolution - 1e-9)))
    off = (np.arange(n) + 0.5) / n
    bx = (ox + (c[:, None, None] + off[None, :, None]) * res).repeat(n, axis=2).ravel()
    by = (oy + (r[:, None, None] + off[None, None, :]) * res).repeat(n, axis=1).ravel()
    return cells_under(bx, by, pose, grid)


def cells_under(bx: np.ndarray, by: np.ndarray, pose, grid: OccupancyGrid) -> tuple[np.ndarray, np.ndarray]:
    """Unique (rows, cols) of ``grid`` holding the body-frame points ``(bx, by)`` seen from
    ``pose = (x, y, yaw)``; points off ``grid`` are dropped."""
    x, y, yaw = (float(v) for v in np.asarray(pose, dtype=np.float64)[:3])
    cy, sy = math.cos(yaw), math.sin(yaw)
    world = np.stack([x + cy * bx - sy * by, y + sy * bx + cy * by], axis=-1)
    gr, gc = grid.world_to_cell(world)
    rows, cols = grid.shape
    inside = (gr >= 0) & (gr < rows) & (gc >= 0) & (gc < cols)
    flat = np.unique(gr[inside] * cols + gc[inside])
    return flat // cols, flat % cols


def _to_grid_cells(bev: BEVGrid, mask: np.ndarray, pose, grid: OccupancyGrid,
                   max_range_m: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Unique (rows, cols) of ``grid`` under the centres of ``bev``'s ``mask`` cells seen from ``pose``."""
    r, c = np.nonzero(mask)
    res = bev.resolution
    bx = bev.origin_xy[0] + (c + 0.5) * res
    by = bev.origin_xy[1] + (r + 0.5) * res
    if max_range_m is not None:
        near = np.hypot(bx, by) <= max_range_m
        bx, by = bx[near], by[near]
    if len(bx) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return cells_under(bx, by, pose, grid)


def bev_seen_cells(bev: BEVGrid, pose, grid: OccupancyGrid, max_range_m: float | None = None):
    """This frame's observation as cells of ``grid``: ``((rows, cols) of obstacle points,
    (rows, cols) of observed floor)``, each BEV cell by its centre (no inflation to undo, no
    memory: :meth:`BEVGrid.frame_layers`), so an obstacle is written at the size it was seen,
    to within the half cell of each raster. BEV cells farther than ``max_range_m`` from the robot
    centre are dropped."""
    obstacle, floor = bev.frame_layers()
    if obstacle is None or floor is None:
        raise ValueError("the BEV carries no raw layers (floor, obstacle_raw); use odg.mapping.bev")
    obstacle = np.asarray(obstacle, dtype=bool)
    return (_to_grid_cells(bev, obstacle, pose, grid, max_range_m),
            _to_grid_cells(bev, np.asarray(floor, dtype=bool) & ~obstacle, pose, grid, max_range_m))
