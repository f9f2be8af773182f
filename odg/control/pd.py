"""PD waypoint controller of NoMaD's deployment (visualnav-transformer ``deployment/src/
pd_controller.py``), with its constants as arguments.

For a body-frame waypoint ``(dx, dy)`` (x forward, y left, metres)::

    |dx| < eps:  v = 0,        w = sign(dy) * pi / (2 dt)      (turn in place)
    otherwise:   v = dx / dt,  w = atan(dy / dx) / dt
    v <- clip(v, 0, max_v),  w <- clip(w, -max_w, max_w)

As in the original, a waypoint behind the robot (dx < 0) gives v = 0 (turn in place) with
``w = atan(dy/dx)/dt``, whose sign is opposite to dy (the original's behaviour, kept). A 4-vector
``(dx, dy, hx, hy)`` is accepted as in the original: with ``dx ≈ dy ≈ 0`` it turns towards the
heading ``atan2(hy, hx)``.
"""

from __future__ import annotations

import math

import numpy as np

EPS = 1e-8


def _clip_angle(theta: float) -> float:
    """Wrap to (-pi, pi] (the original's ``clip_angle``)."""
    theta = theta % (2 * math.pi)
    return theta if -math.pi < theta < math.pi else theta - 2 * math.pi


def pd_control(
    waypoint,
    dt: float = 0.25,
    max_v: float = 0.31,
    max_w: float = 1.9,
    eps: float = EPS,
) -> tuple[float, float]:
    """Linear and angular velocity ``(v, w)`` driving towards ``waypoint`` within ``dt`` s."""
    wp = np.asarray(waypoint, dtype=np.float64).ravel()
    if wp.size not in (2, 4):
        raise ValueError(f"waypoint must have 2 or 4 values (dx, dy[, hx, hy]), got {wp.size}")
    dx, dy = float(wp[0]), float(wp[1])
    if wp.size == 4 and abs(dx) < eps and abs(dy) < eps:
        v, w = 0.0, _clip_angle(math.atan2(wp[3], wp[2])) / dt
    elif abs(dx) < eps:
        v, w = 0.0, float(np.sign(dy)) * math.pi / (2 * dt)
    else:
        v, w = dx / dt, math.atan(dy / dx) / dt
    return float(np.clip(v, 0.0, max_v)), float(np.clip(w, -max_w, max_w))
