"""Pinhole camera model and floor calibration shared by the overhead and onboard cameras.

Conventions (used by ``odg.sim`` to produce frames and by ``odg.mapping`` to consume them):

* Camera optical frame: x right, y down, z forward (OpenCV). A depth image holds z_c in metres
  (planar depth, not ray length); invalid pixels may be NaN, inf, 0 or out of range.
* Floor frame F (paper §3.1): right-handed with z pointing **down**, so that a point's height
  above the floor is ``h = H_cam - z_w`` with ``p_w = R_floor @ p_c``. Its x axis is the planar
  frame's x and its y axis is the planar frame's -y.
* Planar frame: the frame a grid is built in (world x/y for the overhead camera, the robot body
  frame x forward / y left for the onboard camera). A floor-frame point maps to planar
  ``(origin_xy[0] + x_w, origin_xy[1] - y_w)``; ``origin_xy`` is the camera centre's planar
  position.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class PinholeIntrinsics:
    """Pinhole intrinsics of a ``width`` x ``height`` image."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_hfov(cls, width: int, height: int, hfov_deg: float) -> "PinholeIntrinsics":
        """Square pixels, principal point at the image centre, horizontal field of view.

        ``cx, cy`` are continuous image coordinates in which pixel ``(u, v)`` (integer column,
        row) has its centre at ``(u + 0.5, v + 0.5)``, as OpenGL rasterises (and as
        :func:`odg.mapping.backproject.pixel_rays` reads them).
        """
        f = (width / 2.0) / np.tan(np.radians(hfov_deg) / 2.0)
        return cls(width, height, float(f), float(f), width / 2.0, height / 2.0)

    @property
    def vfov_deg(self) -> float:
        return float(np.degrees(2 * np.arctan((self.height / 2.0) / self.fy)))


@dataclass(frozen=True)
class FloorCalibration:
    """Extrinsics of a camera relative to the floor: ``R_floor`` (3x3), ``H_cam`` (m), and the
    camera centre's position ``origin_xy`` in the planar frame (see module docstring)."""

    R_floor: np.ndarray
    H_cam: float
    origin_xy: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        R = np.asarray(self.R_floor, dtype=np.float64)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6):
            raise ValueError("R_floor must be a 3x3 rotation matrix")
        object.__setattr__(self, "R_floor", R)


def floor_to_planar_rotation() -> np.ndarray:
    """The fixed change of axes from floor frame F (z down) to the planar frame (z up)."""
    return np.diag([1.0, -1.0, -1.0])


def calibration_from_pose(
    position_xyz: np.ndarray, R_planar_from_cam: np.ndarray
) -> FloorCalibration:
    """Build a :class:`FloorCalibration` from a camera pose in the planar frame (z up).

    ``R_planar_from_cam`` maps optical-frame vectors to the planar frame; ``position_xyz`` is
    the camera centre (x, y, height above floor).
    """
    R_floor = floor_to_planar_rotation() @ np.asarray(R_planar_from_cam, dtype=np.float64)
    p = np.asarray(position_xyz, dtype=np.float64)
    return FloorCalibration(R_floor=R_floor, H_cam=float(p[2]), origin_xy=(float(p[0]), float(p[1])))
