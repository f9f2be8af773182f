"""An overhead camera calibrated a little wrong: the map is misregistered against the world.

The camera renders from its true pose; the mapper back-projects with a believed pose that is off
by a translation (dx, dy, dz) and a small rotation (roll, pitch, yaw about the optical frame's
axes), each drawn once per episode from N(0, σ). Every point of the map then lands where the
believed pose puts it (§3.1 with the wrong R_floor, H_cam and origin), and the planner and the
episode use that map. :func:`misregistration` says by how much the floor moved.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from odg.mapping.backproject import backproject_xyh
from odg.mapping.camera import FloorCalibration, PinholeIntrinsics

__all__ = ["CalibrationError", "perturbed", "misregistration"]


@dataclass(frozen=True)
class CalibrationError:
    """Std of the overhead camera's pose error per axis (0: calibrated exactly)."""

    translation_std_m: float = 0.0
    rotation_std_deg: float = 0.0

    @property
    def ideal(self) -> bool:
        return self.translation_std_m == 0 and self.rotation_std_deg == 0

    def scaled(self, k: float) -> "CalibrationError":
        return replace(self, translation_std_m=self.translation_std_m * k, rotation_std_deg=self.rotation_std_deg * k)


def _rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def perturbed(calib: FloorCalibration, error: CalibrationError, rng: np.random.Generator) -> tuple[FloorCalibration, list[float]]:
    """The believed calibration and its pose error ``[dx, dy, dz (m), roll, pitch, yaw (deg)]``
    (six draws, always made). dx, dy move the camera centre in the planar frame, dz its height."""
    z = rng.standard_normal(6)
    t = z[:3] * error.translation_std_m
    r = z[3:] * error.rotation_std_deg
    R = calib.R_floor @ _rotation(*np.radians(r))
    believed = FloorCalibration(R, float(calib.H_cam + t[2]),
                                (float(calib.origin_xy[0] + t[0]), float(calib.origin_xy[1] + t[1])))
    return believed, [round(float(v), 6) for v in (*t, *r)]


def misregistration(depth: np.ndarray, intr: PinholeIntrinsics, true: FloorCalibration, believed: FloorCalibration,
                    floor_band_m: float = 0.05) -> dict:
    """How far the believed calibration moves the frame's floor points (true height within
    ``floor_band_m`` of 0) in the plane and in height: mean and max, metres."""
    x0, y0, h0 = backproject_xyh(depth, intr, true)
    x1, y1, h1 = backproject_xyh(depth, intr, believed)
    floor = np.abs(h0) <= floor_band_m
    if not floor.any():
        return {"planar_mean_m": None, "planar_max_m": None, "height_mean_m": None, "height_max_m": None}
    d = np.hypot(x1[floor] - x0[floor], y1[floor] - y0[floor])
    dh = np.abs(h1[floor] - h0[floor])
    return {"planar_mean_m": round(float(d.mean()), 4), "planar_max_m": round(float(d.max()), 4),
            "height_mean_m": round(float(dh.mean()), 4), "height_max_m": round(float(dh.max()), 4)}
