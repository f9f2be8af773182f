"""Onboard depth frame -> three-state BEV traversability grid in the body frame (paper §3.3.2).

Points from the onboard depth camera (same back-projection as §3.1, planar frame = robot body
frame, x forward, y left, robot centre at (0, 0)) are labelled by height h: floor if
``|h| < tau_f``, obstacle if ``z_min < h < z_max``. Obstacle cells are inflated by
``robot_radius + margin`` with a circular dilation (OpenCV elliptical element of radius
``ceil((robot_radius + margin) / resolution)`` cells), so that a FREE cell is traversable by the
robot centre. States: OBSTACLE (inflated), FREE (observed floor outside the inflation), UNKNOWN
(everything else, including occlusion shadows and the blind zone in front of the bumper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from odg.mapping.backproject import D_MAX, D_MIN, backproject_xyh, cell_indices, valid_pixels
from odg.mapping.camera import FloorCalibration, PinholeIntrinsics

FREE = 0
OBSTACLE = 1
UNKNOWN = -1


@dataclass
class BEVGrid:
    """BEV grid: ``states[row, col]`` int8 (FREE 0 / OBSTACLE 1 / UNKNOWN -1), rows index body y
    (left), cols index body x (forward); ``origin_xy`` is the body-frame corner of cell (0, 0)."""

    states: np.ndarray
    resolution: float
    origin_xy: tuple[float, float]
    floor: np.ndarray | None = None  # (rows, cols) bool: observed floor in this frame
    obstacle_raw: np.ndarray | None = None  # (rows, cols) bool: obstacle points before inflation
    # this frame's own observation where floor/obstacle_raw also hold remembered cells
    # (odg.mapping.obstacle_memory); None: floor/obstacle_raw are this frame's alone
    seen_floor: np.ndarray | None = None
    seen_obstacle: np.ndarray | None = None
    # body-frame positions (K, 2) of the movers a tracker confirmed (None: no tracking)
    movers_xy: np.ndarray | None = None
    # body-frame centres (K, 2) of remembered obstacle cells off the overhead map that this frame
    # does not observe (odg.mapping.obstacle_memory's ``hidden``; None: not reported)
    hidden_xy: np.ndarray | None = None
    # body-frame centres (K, 2) of the 5 cm cells, at any range of the depth gate, holding a point
    # at tall_m or higher (None: not asked for)
    tall_xy: np.ndarray | None = None
    # body-frame centres (K, 2) of the cells holding an obstacle point from the image's top
    # ``clip_rows`` rows (an object whose top the view cuts off), and of those holding obstacle
    # points whose top the view shows below tall_m (none tall, none cut off within a cell); None:
    # not asked for (``clip_rows`` 0)
    clipped_xy: np.ndarray | None = None
    low_xy: np.ndarray | None = None
    # body-frame centres (K, 2) of this frame's obstacle cells that appeared where the floor was
    # seen within the memory (odg.mapping.obstacle_memory with a tracker; None: no tracking)
    appeared_xy: np.ndarray | None = None

    def frame_layers(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """(obstacle points, observed floor) of this frame alone, before inflation and memory."""
        if self.seen_obstacle is not None:
            return self.seen_obstacle, self.seen_floor
        return self.obstacle_raw, self.floor

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Body-frame (x, y) of every cell centre, each (rows, cols)."""
        rows, cols = self.shape
        xs = self.origin_xy[0] + (np.arange(cols) + 0.5) * self.resolution
        ys = self.origin_xy[1] + (np.arange(rows) + 0.5) * self.resolution
        return np.broadcast_to(xs[None, :], (rows, cols)), np.broadcast_to(ys[:, None], (rows, cols))

    @property
    def shape(self) -> tuple[int, int]:
        return self.states.shape  # type: ignore[return-value]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) for ``imshow(states, origin='lower', extent=...)``."""
        ox, oy = self.origin_xy
        rows, cols = self.shape
        return (ox, ox + cols * self.resolution, oy, oy + rows * self.resolution)

    def lookup(self, xy: np.ndarray) -> np.ndarray:
        """States at body-frame points ``xy`` (..., 2); points off the grid read UNKNOWN."""
        xy = np.asarray(xy, dtype=np.float64)
        c = np.floor((xy[..., 0] - self.origin_xy[0]) / self.resolution).astype(np.int64)
        r = np.floor((xy[..., 1] - self.origin_xy[1]) / self.resolution).astype(np.int64)
        rows, cols = self.shape
        inside = (r >= 0) & (r < rows) & (c >= 0) & (c < cols)
        out = np.full(c.shape, UNKNOWN, dtype=np.int8)
        out[inside] = self.states[r[inside], c[inside]]
        return out


def inflation_kernel(radius_m: float, resolution: float) -> np.ndarray:
    """Circular (OpenCV elliptical) structuring element covering ``radius_m``."""
    k = max(0, int(math.ceil(radius_m / resolution - 1e-9)))
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * k + 1, 2 * k + 1))


def traversability_bev(
    depth: np.ndarray,
    intr: PinholeIntrinsics,
    calib: FloorCalibration,
    tau_f: float = 0.08,
    z_min: float = 0.1,
    z_max: float = 2.0,
    resolution: float = 0.05,
    extent: tuple[float, float, float] = (3.0, 3.0, 0.5),
    *,
    robot_radius: float,
    margin: float = 0.05,
    d_min: float = D_MIN,
    d_max: float = D_MAX,
    tall_m: float | None = None,
    clip_rows: int = 0,
) -> BEVGrid:
    """BEV traversability grid (§3.3.2) of one onboard depth frame.

    ``extent = (forward, half_width, back)`` in metres: the grid spans body x in
    ``[-back, forward]`` and y in ``[-half_width, half_width]``. ``calib`` is the onboard camera's
    calibration in the body frame (``origin_xy`` = camera centre in body coordinates). Invalid
    pixels are ignored; a frame without any valid pixel yields an all-UNKNOWN grid. The depth
    gate ``(d_min, d_max)`` is §3.1's (0.3, 8) m. ``robot_radius`` is the robot's (``conf/robot``):
    no body is assumed. ``tall_m`` (beyond the paper): also list ``tall_xy``, the cells (at the
    grid's resolution, inside the depth gate but not only inside the grid) holding a point at least
    this high: a standing person, where the post-map boxes are lower. The camera sees 1 m up only
    beyond ~2.3 m, past most of the grid, so the list is not clipped to it. ``clip_rows`` (with
    ``tall_m``; beyond the paper): also list ``clipped_xy`` and ``low_xy`` (:func:`clip_lists`).
    """
    forward, half_width, back = (float(e) for e in extent)
    cols = int(round((forward + back) / resolution))
    rows = int(round(2 * half_width / resolution))
    origin = (-back, -half_width)

    x, y, h = backproject_xyh(depth, intr, calib, d_min=d_min, d_max=d_max, dtype=np.float32)
    flat, inside = cell_indices(x, y, origin, resolution, (rows, cols))
    floor = np.zeros(rows * cols, dtype=bool)
    obst = np.zeros(rows * cols, dtype=np.uint8)
    floor[flat[inside & (np.abs(h) < tau_f)]] = True
    obst[flat[inside & (h > z_min) & (h < z_max)]] = 1

    tall = clipped = low = None
    if tall_m is not None:
        hi = (h >= tall_m) & (h < z_max)
        cells = np.unique(np.floor(np.stack([x[hi], y[hi]], axis=-1) / resolution).astype(np.int64), axis=0)
        tall = (cells.reshape(-1, 2) + 0.5) * resolution
        if clip_rows > 0:
            valid = valid_pixels(depth, d_min, d_max)  # the pixels of x, y, h, in their order
            top = np.zeros(valid.shape, dtype=bool)
            top[:int(clip_rows)] = True
            clipped, low = clip_lists(x, y, (h > z_min) & (h < z_max), hi, top[valid], resolution)
    floor, obst = floor.reshape(rows, cols), obst.reshape(rows, cols)
    return BEVGrid(states=three_state(floor, obst, robot_radius + margin, resolution), resolution=float(resolution),
                   origin_xy=origin, floor=floor, obstacle_raw=obst.astype(bool), tall_xy=tall,
                   clipped_xy=clipped, low_xy=low)


def clip_lists(x: np.ndarray, y: np.ndarray, obstacle: np.ndarray, tall: np.ndarray, top: np.ndarray,
               resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """(clipped, low) body-frame cell centres (K, 2) of one frame's points (beyond the paper).

    The onboard camera sees ``tall_m`` up only beyond ~2 m: nearer, a standing person and a box
    look alike, both cut off by the image's upper edge. ``clipped``: the cells of obstacle points in
    the top image rows (``top``), an object taller than the view there; ``low``: the cells of
    obstacle points whose top the view shows, below ``tall_m`` (no tall or clipped point within one
    cell: the rays of one image column fan out a little under the camera's pitch).
    """
    ij = np.floor(np.stack([x, y], axis=-1) / resolution).astype(np.int64)
    key = (ij[:, 0] + _KEY_OFF) * _KEY_MUL + (ij[:, 1] + _KEY_OFF)
    clipped = np.unique(key[obstacle & top])
    high = np.unique(key[obstacle & (top | tall)])
    near_high = np.unique((high[:, None] + _NEIGHBOURS[None, :]).ravel())
    low = np.setdiff1d(np.unique(key[obstacle & ~tall]), near_high, assume_unique=True)
    return _centres(clipped, resolution), _centres(low, resolution)


# cell keys: body-frame cell (i, j) -> one int64 (a depth gate of 8 m is 160 cells at 5 cm)
_KEY_OFF, _KEY_MUL = 1 << 15, 1 << 16
_NEIGHBOURS = np.array([di * _KEY_MUL + dj for di in (-1, 0, 1) for dj in (-1, 0, 1)], dtype=np.int64)


def _centres(keys: np.ndarray, resolution: float) -> np.ndarray:
    ij = np.stack([keys // _KEY_MUL - _KEY_OFF, keys % _KEY_MUL - _KEY_OFF], axis=-1)
    return (ij.reshape(-1, 2) + 0.5) * resolution


def three_state(floor: np.ndarray, obstacle: np.ndarray, inflation_m: float, resolution: float) -> np.ndarray:
    """FREE where floor was observed, OBSTACLE within ``inflation_m`` of an obstacle cell (wins),
    UNKNOWN elsewhere."""
    inflated = cv2.dilate(obstacle.astype(np.uint8), inflation_kernel(inflation_m, resolution))
    states = np.full(floor.shape, UNKNOWN, dtype=np.int8)
    states[floor] = FREE
    states[inflated.astype(bool)] = OBSTACLE
    return states
