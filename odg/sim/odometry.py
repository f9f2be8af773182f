"""Odometry: the pose tracked incrementally from the known start (paper §3.3.1).

Pure numpy. Integrates body-frame increments (what wheel encoders and a gyro measure) with an
optional noise model of the *systematic* errors of a wheel odometry (a wrong wheel diameter, a
wrong wheelbase, unequal wheels: the errors that dominate on smooth indoor floors, Borenstein &
Feng 1996). Three error parameters are drawn once per :class:`Odometry` (i.e. per episode) from
its ``seed`` and then applied to every increment:

* a distance scale error ``e_t ~ N(0, trans_frac_std)``: every translation increment is
  multiplied by ``1 + e_t``. After travelling ``d`` metres straight the estimated position is off
  by ``e_t * d`` along the track, so the std of the translation error is exactly
  ``trans_frac_std * d`` (``trans_frac_std`` = std of the translation error per metre travelled;
  0.1 = 10 % of the distance).
* a rotation scale error ``e_r ~ N(0, rot_frac_std)``: every heading increment is multiplied by
  ``1 + e_r``. After turning ``a`` radians (net, signed: turning left and back right by the same
  angle cancels, as a gyro or wheelbase scale error does) the heading is off by ``e_r * a``, std
  ``rot_frac_std * |a|`` (``rot_frac_std`` = std of the heading error per radian turned).
* a heading drift rate ``b ~ N(0, yaw_drift_std)`` rad/m: every increment adds ``b * dist`` to
  the heading, ``dist`` its distance travelled. After ``d`` metres the heading is off by ``b * d``,
  std ``yaw_drift_std * d`` (0.1 rad/m = 5.7°/m). The heading error also bends the estimated
  track: lateral error ``b * d**2 / 2`` after ``d`` metres straight.

Because the errors are per-episode factors, not per-increment draws, the accumulated error
depends only on the motion (distance travelled, rotation), never on how it is cut into
increments: the same at any physics rate. (The heading errors are exact sums; the position turns
each increment by half its own heading error, the midpoint rule, which leaves a second-order
residual only: 2e-5 m after a 1.2 m arc at k = 0.05 cut into 40 or 300 increments.) (The earlier model drew fresh noise per physics step,
so its error grew with the square root of the number of steps and the stated stds did not hold:
at 60 Hz, 0.3 m/s and k = 0.1 it gave ~0.7 % per metre instead of 10 %.) Random, non-systematic
errors (a random walk) are not modelled. With all three stds 0 the integration is exact and
bit-identical to pure dead reckoning.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OdometryNoise:
    trans_frac_std: float = 0.0  # std of the distance scale error: translation error std per metre travelled
    rot_frac_std: float = 0.0  # std of the rotation scale error: heading error std per radian turned
    yaw_drift_std: float = 0.0  # std of the heading drift rate: heading error std per metre travelled (rad/m)


class Odometry:
    """Dead-reckoned pose (x, y, yaw) in the world frame, starting from a known pose.

    ``scale_error``, ``rot_scale_error`` and ``drift_rate`` are this odometry's systematic errors,
    drawn once from ``seed`` (all 0 without noise); see the module docstring for the model.
    """

    def __init__(self, start_pose, noise: OdometryNoise = OdometryNoise(), seed: int = 0):
        self.pose = np.asarray(start_pose, dtype=np.float64).copy()
        self.noise = noise
        self._rng = np.random.default_rng(seed)
        self._noisy = any(v > 0 for v in (noise.trans_frac_std, noise.rot_frac_std, noise.yaw_drift_std))
        z = self._rng.standard_normal(3)  # always drawn in this order, whichever stds are zero
        if self._noisy:
            self.scale_error = float(noise.trans_frac_std * z[0])
            self.rot_scale_error = float(noise.rot_frac_std * z[1])
            self.drift_rate = float(noise.yaw_drift_std * z[2])
        else:
            self.scale_error = self.rot_scale_error = self.drift_rate = 0.0

    def integrate(self, increments: np.ndarray) -> np.ndarray:
        """Apply body-frame increments (n, 3) = (dx, dy, dyaw) one after another."""
        x, y, th = self.pose
        st, sr, b = 1.0 + self.scale_error, 1.0 + self.rot_scale_error, self.drift_rate
        for dx, dy, dth in np.atleast_2d(increments):
            if self._noisy:
                dist = math.hypot(dx, dy)
                extra = dth * (sr - 1.0) + b * dist  # this increment's heading error
                # the heading error grows linearly over the increment: turn the translation by
                # its mean, half of it (midpoint rule), so cutting the motion finer changes nothing
                ce, se = math.cos(extra / 2), math.sin(extra / 2)
                dx, dy = (ce * dx - se * dy) * st, (se * dx + ce * dy) * st
                dth = dth + extra
            c, s_ = math.cos(th), math.sin(th)
            x += c * dx - s_ * dy
            y += s_ * dx + c * dy
            th = (th + dth + math.pi) % (2 * math.pi) - math.pi
        self.pose = np.array([x, y, th])
        return self.pose.copy()
