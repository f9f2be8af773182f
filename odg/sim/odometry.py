"""Odometry: the pose tracked incrementally from the known start (paper §3.3.1).

Pure numpy. Integrates body-frame increments (what wheel encoders and a gyro measure) with an
optional noise model: per-step Gaussian noise on translation proportional to the distance moved
and on heading proportional to the rotation plus a constant drift rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OdometryNoise:
    trans_frac_std: float = 0.0  # std of translation error per metre travelled
    rot_frac_std: float = 0.0  # std of heading error per radian turned
    yaw_drift_std: float = 0.0  # std of heading error per metre travelled (rad/m)


class Odometry:
    """Dead-reckoned pose (x, y, yaw) in the world frame, starting from a known pose."""

    def __init__(self, start_pose, noise: OdometryNoise = OdometryNoise(), seed: int = 0):
        self.pose = np.asarray(start_pose, dtype=np.float64).copy()
        self.noise = noise
        self._rng = np.random.default_rng(seed)
        self._noisy = any(v > 0 for v in (noise.trans_frac_std, noise.rot_frac_std, noise.yaw_drift_std))

    def integrate(self, increments: np.ndarray) -> np.ndarray:
        """Apply body-frame increments (n, 3) = (dx, dy, dyaw) one after another."""
        x, y, th = self.pose
        for dx, dy, dth in np.atleast_2d(increments):
            if self._noisy:
                dist = math.hypot(dx, dy)
                s = 1.0 + self._rng.normal(0.0, self.noise.trans_frac_std)
                dx, dy = dx * s, dy * s
                dth += self._rng.normal(0.0, self.noise.rot_frac_std) * abs(dth)
                dth += self._rng.normal(0.0, self.noise.yaw_drift_std) * dist
            c, s_ = math.cos(th), math.sin(th)
            x += c * dx - s_ * dy
            y += s_ * dx + c * dy
            th = (th + dth + math.pi) % (2 * math.pi) - math.pi
        self.pose = np.array([x, y, th])
        return self.pose.copy()
