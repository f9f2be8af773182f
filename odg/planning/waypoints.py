"""Active intermediate waypoint along the segmented path and the desired body-frame direction
(paper §3.2-3.3: d^rel points from the robot to the active waypoint, rotated into the body frame).

Switching rule of :class:`ActiveWaypointTracker`: the active waypoint is the next RDP breakpoint
ahead of the robot, ``p_{b_k}`` (k >= 1). At each update the robot position is projected onto the
dense path, searching only the stretch of arc length ``[s, s + projection_window]`` ahead of the
current progress ``s`` (progress is monotone: it never decreases, and a loop of the path passing
near the robot later on cannot be jumped to). The active breakpoint advances (possibly several at
once) while either the robot is within ``switch_radius`` of it or the progress ``s`` has reached
its arc length. The final breakpoint (the goal) stays active for good.
"""

from __future__ import annotations

import math

import numpy as np


def body_direction(pose, target_xy) -> np.ndarray:
    """Unit vector (2,) from ``pose = (x, y, yaw)`` towards ``target_xy`` in the body frame
    (x forward, y left); (1, 0) when the target coincides with the robot position."""
    x, y, yaw = (float(v) for v in pose[:3])
    d = np.asarray(target_xy, dtype=np.float64)[:2] - (x, y)
    c, s = np.cos(yaw), np.sin(yaw)
    b = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
    n = float(np.hypot(*b))
    return b / n if n > 1e-12 else np.array([1.0, 0.0])


def body_xy(pose, xy) -> np.ndarray:
    """World points ``xy`` (..., 2) in the body frame of ``pose = (x, y, yaw)`` (x forward, y left)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = np.asarray(xy, dtype=np.float64) - np.asarray(pose[:2], dtype=np.float64)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


class ActiveWaypointTracker:
    """Tracks the active breakpoint of a dense path ``points`` (N, 2) with RDP ``breakpoints``."""

    def __init__(
        self,
        points: np.ndarray,
        breakpoints: np.ndarray,
        switch_radius: float = 0.4,
        projection_window: float = 2.0,
    ) -> None:
        self.points = np.asarray(points, dtype=np.float64)
        self.breakpoints = np.asarray(breakpoints, dtype=np.int64)
        if len(self.points) < 2 or len(self.breakpoints) < 2:
            raise ValueError("tracker needs a path of >= 2 points and >= 2 breakpoints")
        if self.breakpoints[0] != 0 or self.breakpoints[-1] != len(self.points) - 1:
            raise ValueError("breakpoints must start at 0 and end at len(points) - 1")
        self.switch_radius = float(switch_radius)
        self.projection_window = float(projection_window)
        seg = np.diff(self.points, axis=0)
        self._seg = seg
        self._seg_len2 = np.einsum("ij,ij->i", seg, seg)
        self._arc = np.concatenate([[0.0], np.cumsum(np.sqrt(self._seg_len2))])
        self._bp_arc = self._arc[self.breakpoints]
        self.progress_m = 0.0
        self.active = 1  # index into breakpoints of the active waypoint

    @property
    def arc_m(self) -> np.ndarray:
        """Arc length (m) along the path at each of its points (0 at the first)."""
        return self._arc

    @property
    def active_xy(self) -> np.ndarray:
        return self.points[self.breakpoints[self.active]]

    @property
    def segment_index(self) -> int:
        """Index k of the segment S_k = (p_{b_k}, p_{b_{k+1}}) being followed."""
        return self.active - 1

    def _project(self, xy: np.ndarray) -> float:
        """Arc length of the closest point of the path within the window ahead of progress."""
        s0, s1 = self.progress_m, self.progress_m + self.projection_window
        n = len(self._seg)
        i0 = min(n - 1, max(0, int(np.searchsorted(self._arc, s0, side="right")) - 1))
        i1 = min(n, int(np.searchsorted(self._arc, s1, side="right")))
        i1 = max(i1, i0 + 1)
        a, ab, l2 = self.points[i0:i1], self._seg[i0:i1], self._seg_len2[i0:i1]
        t = np.where(l2 > 0, np.einsum("ij,ij->i", xy - a, ab) / np.where(l2 > 0, l2, 1.0), 0.0)
        t = np.clip(t, 0.0, 1.0)
        d2 = np.sum((a + t[:, None] * ab - xy) ** 2, axis=1)
        k = int(np.argmin(d2))
        return float(self._arc[i0 + k] + t[k] * np.sqrt(l2[k]))

    def update(self, xy) -> tuple[np.ndarray, int]:
        """Advance with the robot position ``xy``; returns (active waypoint (2,), segment index)."""
        xy = np.asarray(xy, dtype=np.float64)[:2]
        self.progress_m = max(self.progress_m, min(self._project(xy), self._arc[-1]))
        last = len(self.breakpoints) - 1
        while self.active < last and (
            np.hypot(*(self.active_xy - xy)) < self.switch_radius
            or self.progress_m >= self._bp_arc[self.active] - 1e-9
        ):
            self.active += 1
        return self.active_xy.copy(), self.segment_index
