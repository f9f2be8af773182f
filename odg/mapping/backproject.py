"""Back-projection of a depth frame to planar points with heights above the floor (paper §3.1).

For every valid pixel (u, v) with planar depth d, the optical-frame point is
``p_c = d * ((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1)`` (pinhole model; pixel centres at
half-integers, so ``cx = W/2`` is the image centre as in
:meth:`~odg.mapping.camera.PinholeIntrinsics.from_hfov`), ``p_w = R_floor p_c`` and
``h = H_cam - z_w``; the planar position is ``(origin_xy[0] + x_w, origin_xy[1] - y_w)``
(conventions of :mod:`odg.mapping.camera`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from odg.mapping.camera import FloorCalibration, PinholeIntrinsics

D_MIN = 0.3  # paper §3.1: valid pixels 0.3 m < d < 8 m
D_MAX = 8.0


@lru_cache(maxsize=16)
def pixel_rays(intr: PinholeIntrinsics, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Normalised optical-frame coordinates ``x/z`` (W',) and ``y/z`` (H',) of the (strided)
    pixel centres; cached per (intrinsics, stride), read-only."""
    u = (np.arange(0, intr.width, stride, dtype=np.float64) + 0.5 - intr.cx) / intr.fx
    v = (np.arange(0, intr.height, stride, dtype=np.float64) + 0.5 - intr.cy) / intr.fy
    u.setflags(write=False)
    v.setflags(write=False)
    return u, v


@lru_cache(maxsize=16)
def _floor_rays(intr: PinholeIntrinsics, stride: int, R_bytes: bytes) -> np.ndarray:
    """``R_floor @ (x/z, y/z, 1)`` per pixel, (3, H', W') float32; cached per rotation."""
    R = np.frombuffer(R_bytes, dtype=np.float64).reshape(3, 3)
    u, v = pixel_rays(intr, stride)
    rays = np.empty((3, v.size, u.size), dtype=np.float32)
    for i in range(3):
        rays[i] = R[i, 0] * u[None, :] + R[i, 1] * v[:, None] + R[i, 2]
    rays.setflags(write=False)
    return rays


def _check_frame(depth: np.ndarray, intr: PinholeIntrinsics) -> np.ndarray:
    depth = np.asarray(depth)
    if depth.shape != (intr.height, intr.width):
        raise ValueError(
            f"depth frame has shape {depth.shape}, intrinsics expect "
            f"({intr.height}, {intr.width}); pass the matching PinholeIntrinsics"
        )
    return depth


def backproject_xyh(
    depth: np.ndarray,
    intr: PinholeIntrinsics,
    calib: FloorCalibration,
    d_min: float = D_MIN,
    d_max: float = D_MAX,
    stride: int = 1,
    dtype=np.float64,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`backproject` as three contiguous arrays ``(x, y, h)`` (N,) of ``dtype`` (float32
    is about twice as fast and exact to ~1e-6 m at room scale)."""
    depth = _check_frame(depth, intr)
    d = depth[::stride, ::stride].astype(np.float32, copy=False)
    valid = _valid(d, d_min, d_max)
    rays = _floor_rays(intr, stride, np.ascontiguousarray(calib.R_floor, dtype=np.float64).tobytes())
    z = d[valid].astype(dtype, copy=False)
    x = rays[0][valid] * z  # x_w
    x += dtype(calib.origin_xy[0])
    y = rays[1][valid] * z  # y_w
    np.subtract(dtype(calib.origin_xy[1]), y, out=y)
    h = rays[2][valid] * z  # z_w
    np.subtract(dtype(calib.H_cam), h, out=h)
    return x, y, h


def valid_pixels(depth: np.ndarray, d_min: float = D_MIN, d_max: float = D_MAX, stride: int = 1) -> np.ndarray:
    """The (strided) pixels :func:`backproject_xyh` keeps, (H', W') bool; its points are these
    pixels in row-major order."""
    return _valid(np.asarray(depth)[::stride, ::stride].astype(np.float32, copy=False), d_min, d_max)


def _valid(d: np.ndarray, d_min: float, d_max: float) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return (d > d_min) & (d < d_max)  # False for NaN; inf fails d < d_max


def backproject(
    depth: np.ndarray,
    intr: PinholeIntrinsics,
    calib: FloorCalibration,
    d_min: float = D_MIN,
    d_max: float = D_MAX,
    stride: int = 1,
) -> np.ndarray:
    """Planar points ``(x, y, h)`` (N, 3) float64 of the valid pixels of ``depth`` (§3.1).

    A pixel is valid when its depth is finite and ``d_min < d < d_max`` (NaN, inf, 0 and negative
    values are therefore dropped). ``stride`` subsamples rows and columns.
    """
    return np.stack(backproject_xyh(depth, intr, calib, d_min, d_max, stride), axis=1)


def cell_indices(
    x: np.ndarray, y: np.ndarray, origin_xy, resolution: float, shape: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """Flat cell index ``row * cols + col`` of points (x, y) on a raster with cell (0, 0)'s corner
    at ``origin_xy`` (rows = y), and the mask of points inside it (indices outside are garbage)."""
    rows, cols = shape
    inv = 1.0 / resolution
    fx = (x - x.dtype.type(origin_xy[0])) * x.dtype.type(inv)
    fy = (y - y.dtype.type(origin_xy[1])) * y.dtype.type(inv)
    inside = (fx >= 0) & (fx < cols) & (fy >= 0) & (fy < rows)
    flat = fy.astype(np.int64) * cols + fx.astype(np.int64)  # truncation = floor where inside
    return flat, inside
