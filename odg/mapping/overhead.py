"""Overhead depth frame -> occupancy grid M (paper §3.1).

Valid pixels are back-projected (:func:`~odg.mapping.backproject.backproject`) and labelled by
height: free if ``h_lo <= h <= h_hi``, occupied if ``h_hi < h < h_ceil``, ignored otherwise.
They are rasterised at ``resolution`` over the observed footprint; a cell holding an occupied
point is occupied (occupied wins over free), one holding only free points is free, the rest is
unknown. The occupied mask is then despeckled by a morphological closing followed by an opening
with a 3x3 elliptical element (OpenCV). A cell the opening clears becomes free if it held a free
point, else unknown; a cell the closing fills becomes occupied.
"""

from __future__ import annotations

import cv2
import numpy as np

from odg.errors import DepthError
from odg.mapping.backproject import D_MAX, D_MIN, backproject_xyh, cell_indices
from odg.mapping.camera import FloorCalibration, PinholeIntrinsics
from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid

_KERNEL3 = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3))
_SNAP_EPS = 1e-9


def snapped_bounds(x: np.ndarray, y: np.ndarray, resolution: float) -> tuple[float, float, float, float]:
    """Bounding box of the points (x, y) snapped outwards to multiples of ``resolution``."""
    lo = np.floor(np.array([x.min(), y.min()], dtype=np.float64) / resolution + _SNAP_EPS)
    hi = np.ceil(np.array([x.max(), y.max()], dtype=np.float64) / resolution - _SNAP_EPS)
    lo, hi = lo * resolution, hi * resolution
    hi = np.maximum(hi, lo + resolution)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def overhead_occupancy(
    depth: np.ndarray,
    intr: PinholeIntrinsics,
    calib: FloorCalibration,
    h_lo: float = -0.05,
    h_hi: float = 0.08,
    h_ceil: float = 2.5,
    resolution: float = 0.05,
    bounds: tuple[float, float, float, float] | None = None,
    d_min: float = D_MIN,
    d_max: float = D_MAX,
) -> OccupancyGrid:
    """Occupancy grid of one overhead depth frame (§3.1; thresholds (h_lo, h_hi, h_ceil)).

    ``bounds = (xmin, ymin, xmax, ymax)`` in planar metres; default: the bounding box of the valid
    points snapped outwards to the resolution. Raises :class:`DepthError` if no pixel is valid.
    """
    x, y, h = backproject_xyh(depth, intr, calib, d_min=d_min, d_max=d_max, dtype=np.float32)
    if x.size == 0:
        raise DepthError(
            f"overhead depth frame has no valid pixel (none finite within ({d_min}, {d_max}) m); "
            "check the overhead camera's pose and depth units"
        )
    if bounds is None:
        bounds = snapped_bounds(x, y, resolution)
    xmin, ymin, xmax, ymax = (float(b) for b in bounds)
    if not (xmax > xmin and ymax > ymin):
        raise ValueError(f"bounds {bounds} must satisfy xmin < xmax and ymin < ymax")
    cols = max(1, int(round((xmax - xmin) / resolution)))
    rows = max(1, int(round((ymax - ymin) / resolution)))

    free_pt = (h >= h_lo) & (h <= h_hi)
    occ_pt = (h > h_hi) & (h < h_ceil)
    flat, inside = cell_indices(x, y, (xmin, ymin), resolution, (rows, cols))

    free_cells = np.zeros(rows * cols, dtype=bool)
    occ_cells = np.zeros(rows * cols, dtype=np.uint8)
    free_cells[flat[inside & free_pt]] = True
    occ_cells[flat[inside & occ_pt]] = 1
    occ = occ_cells.reshape(rows, cols)
    occ = cv2.morphologyEx(occ, cv2.MORPH_CLOSE, _KERNEL3)
    occ = cv2.morphologyEx(occ, cv2.MORPH_OPEN, _KERNEL3)

    grid = np.full((rows, cols), UNKNOWN, dtype=np.int8)
    grid[free_cells.reshape(rows, cols)] = FREE
    grid[occ.astype(bool)] = OCCUPIED
    return OccupancyGrid(grid=grid, origin_xy=(xmin, ymin), resolution=resolution)
