"""Ground-truth raster of a scene (walls, furniture, post-map obstacles) for metrics and tests.

Pure numpy + OpenCV: footprints are filled polygons on a grid covering the room. Used for SPL's
shortest feasible path on the TRUE scene (§4.1.2) and for checking the overhead mapper.
"""

from __future__ import annotations

from typing import Iterable

import cv2
import numpy as np

from odg.mapping.grid import OccupancyGrid
from odg.sim.layout import Layout, Obstacle


def footprint_mask(obstacles: Iterable[Obstacle], shape: tuple[int, int], origin_xy, resolution: float) -> np.ndarray:
    """Boolean (rows=y, cols=x) mask of the cells whose centre lies in any footprint."""
    mask = np.zeros(shape, dtype=np.uint8)
    sub = 8  # cv2.fillPoly fixed-point sub-pixel bits, for footprints not aligned to cells
    for o in obstacles:
        pts = (np.asarray(o.footprint()) - np.asarray(origin_xy)) / resolution - 0.5
        cv2.fillPoly(mask, [np.round(pts * (1 << sub)).astype(np.int32)], 1, lineType=cv2.LINE_8, shift=sub)
    return mask.astype(bool)


def scene_grid(layout: Layout, extra: Iterable[Obstacle] = (), resolution: float = 0.05,
               include_walls: bool = True) -> OccupancyGrid:
    """Fully known occupancy grid of the true scene over the room plus one wall-thickness rim."""
    W, D = layout.room.size
    t = layout.room.wall_thickness
    origin = (-t, -t)
    shape = (int(np.ceil((D + 2 * t) / resolution)), int(np.ceil((W + 2 * t) / resolution)))
    occ = footprint_mask(list(layout.furniture) + list(extra), shape, origin, resolution)
    if include_walls:
        ys = origin[1] + (np.arange(shape[0]) + 0.5) * resolution
        xs = origin[0] + (np.arange(shape[1]) + 0.5) * resolution
        occ |= (ys[:, None] < 0) | (ys[:, None] > D) | (xs[None, :] < 0) | (xs[None, :] > W)
    return OccupancyGrid(grid=occ.astype(np.int8), origin_xy=origin, resolution=resolution)
