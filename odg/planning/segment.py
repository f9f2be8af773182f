"""RDP segmentation of the planned path into constant-heading segments (paper §3.2, Eqs. 1-2).

We implement Ramer-Douglas-Peucker ourselves because the pipeline needs the breakpoint *indices*
``b_k`` into the dense path (the waypoint tracker projects the robot onto the dense path and
compares progress with ``b_k``), while shapely's ``simplify(preserve_topology=False)`` returns
only coordinates. The distance used is the point-to-chord-*segment* distance, as in GEOS (so the
result equals shapely's coordinates); it equals Eq. 1's perpendicular distance whenever the point
projects inside the chord (always so for a path that progresses along its chord) and stays
defined for a closed chord ``p_0 = p_N``. A vertex is kept when its distance exceeds ``epsilon``
(ties: the first maximum), as GEOS does.

Default ``epsilon = 0.15`` m (3 cells at 0.05 m): well above the residual grid jitter of the
string-pulled planner path (< 1 cell), so straight runs give one segment, and below the robot
radius (the TurtleBot 4's 0.17 m in ``conf/robot``; a larger robot only widens the margin), so the
simplified polyline never strays from the planned path by more than the clearance the planner keeps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_EPSILON = 0.15


@dataclass
class Segmentation:
    """Dense ``points`` (N, 2), ``breakpoints`` (M+1,) indices, and per-segment ``headings`` θ_k
    (M,) rad and unit ``directions`` d̂_k (M, 2) (Eq. 2)."""

    points: np.ndarray
    breakpoints: np.ndarray
    headings: np.ndarray
    directions: np.ndarray

    @property
    def num_segments(self) -> int:
        return int(len(self.headings))


def _segment_distance(pts: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of ``pts`` (K, 2) to segment a-b (Eq. 1 when the projection is inside a-b)."""
    ab = b - a
    ap = pts - a
    den = float(ab @ ab)
    if den == 0.0:
        return np.hypot(ap[:, 0], ap[:, 1])
    t = np.clip((ap @ ab) / den, 0.0, 1.0)
    d = ap - t[:, None] * ab
    return np.hypot(d[:, 0], d[:, 1])


def rdp_indices(points: np.ndarray, epsilon: float = DEFAULT_EPSILON) -> np.ndarray:
    """Indices (sorted, int) of the RDP breakpoints of polyline ``points`` (N, 2); always holds
    0 and N-1 (Eq. 1, iterative with an explicit stack)."""
    pts = np.asarray(points, dtype=np.float64)
    n = len(pts)
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    if n <= 2:
        return np.arange(n, dtype=np.int64)
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        i, j = stack.pop()
        if j <= i + 1:
            continue
        d = _segment_distance(pts[i + 1 : j], pts[i], pts[j])
        k = int(np.argmax(d))
        if d[k] > epsilon:
            k += i + 1
            keep[k] = True
            stack.append((k, j))
            stack.append((i, k))
    return np.flatnonzero(keep).astype(np.int64)


def segment_headings(points: np.ndarray, breakpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Headings θ_k = atan2(Δy_k, Δx_k) (M,) and unit directions (cos θ_k, sin θ_k) (M, 2) of the
    segments between consecutive breakpoints (Eq. 2)."""
    p = np.asarray(points, dtype=np.float64)[np.asarray(breakpoints, dtype=np.int64)]
    delta = np.diff(p, axis=0)
    theta = np.arctan2(delta[:, 1], delta[:, 0])
    return theta, np.stack([np.cos(theta), np.sin(theta)], axis=1)


def segment_path(points: np.ndarray, epsilon: float = DEFAULT_EPSILON) -> Segmentation:
    """RDP breakpoints and segment headings of a dense path (§3.2)."""
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2:
        raise ValueError(f"a path needs at least 2 points to segment, got {len(pts)}")
    bp = rdp_indices(pts, epsilon)
    theta, dirs = segment_headings(pts, bp)
    return Segmentation(points=pts, breakpoints=bp, headings=theta, directions=dirs)
