"""Analytic depth rendering for tests and benchmarks: a floor plane plus axis-aligned boxes seen by
a pinhole camera (conventions of ``odg.mapping.camera``; pixel centres at u + 0.5)."""

from __future__ import annotations

import numpy as np

from odg.mapping.camera import FloorCalibration, PinholeIntrinsics, calibration_from_pose

# box = (xmin, ymin, xmax, ymax, height) in the planar frame (z up, floor at z = 0)


def rot_x(deg: float) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(deg: float) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def down_calibration(xyz, tilt_x_deg: float = 0.0, tilt_y_deg: float = 0.0) -> FloorCalibration:
    """Camera at ``xyz`` looking straight down (image x = +x, image y = -y), then tilted."""
    R = rot_y(tilt_y_deg) @ rot_x(tilt_x_deg) @ np.diag([1.0, -1.0, -1.0])
    return calibration_from_pose(np.asarray(xyz, float), R)


def forward_calibration(xyz, pitch_down_deg: float = 0.0) -> FloorCalibration:
    """Body-frame camera at ``xyz`` looking along +x (image x = -y, image y = -z), pitched down."""
    R = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    return calibration_from_pose(np.asarray(xyz, float), rot_y(pitch_down_deg) @ R)


def render_depth(intr: PinholeIntrinsics, calib: FloorCalibration, boxes=()) -> np.ndarray:
    """Planar depth z_c (H, W) float32 of the floor and ``boxes``; inf where a ray hits nothing."""
    u = (np.arange(intr.width) + 0.5 - intr.cx) / intr.fx
    v = (np.arange(intr.height) + 0.5 - intr.cy) / intr.fy
    rays = np.stack(np.broadcast_arrays(u[None, :], v[:, None], np.ones((1, 1))), axis=-1)
    w = rays @ calib.R_floor.T  # floor frame (z down), per unit z_c
    d = np.stack([w[..., 0], -w[..., 1], -w[..., 2]], axis=-1)  # planar frame (z up)
    c = np.array([calib.origin_xy[0], calib.origin_xy[1], calib.H_cam])
    t = np.full(d.shape[:2], np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        tf = -c[2] / d[..., 2]
        t = np.where(tf > 0, tf, t)
        inv = 1.0 / d
        for x0, y0, x1, y1, hgt in boxes:
            lo = (np.array([x0, y0, 0.0]) - c) * inv
            hi = (np.array([x1, y1, hgt]) - c) * inv
            tmin = np.nanmax(np.minimum(lo, hi), axis=-1)
            tmax = np.nanmin(np.maximum(lo, hi), axis=-1)
            hit = (tmax >= tmin) & (tmax > 0)
            tb = np.where(tmin > 0, tmin, 0.0)
            t = np.where(hit & (tb < t), tb, t)
    return t.astype(np.float32)


def box_mask(shape, origin_xy, resolution, boxes) -> np.ndarray:
    """Cells (rows = y, cols = x) whose centre lies inside a box footprint (closed, 1e-9 m slack
    so that a centre exactly on an edge counts despite float rounding)."""
    rows, cols = shape
    x = origin_xy[0] + (np.arange(cols) + 0.5) * resolution
    y = origin_xy[1] + (np.arange(rows) + 0.5) * resolution
    m = np.zeros(shape, dtype=bool)
    for x0, y0, x1, y1, _ in boxes:
        e = 1e-9
        m |= ((x >= x0 - e) & (x <= x1 + e))[None, :] & ((y >= y0 - e) & (y <= y1 + e))[:, None]
    return m


ROOM_BOXES = [
    (1.3, 1.05, 2.7, 1.75, 0.75),  # table
    (1.8, 1.9, 2.25, 2.35, 0.9),  # chair
    (5.0, 3.0, 5.6, 4.2, 1.8),  # cabinet
    (8.45, 0.35, 8.75, 0.65, 0.4),  # bin
    (6.5, 0.8, 7.5, 1.6, 0.5),  # low box
]


def room_walls(size=(9.2, 5.2), thickness=0.1, height=2.5):
    sx, sy = size
    t = thickness
    return [
        (-t, -t, sx + t, 0.0, height),
        (-t, sy, sx + t, sy + t, height),
        (-t, 0.0, 0.0, sy, height),
        (sx, 0.0, sx + t, sy, height),
    ]
