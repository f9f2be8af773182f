"""Moving obstacles (people) from the onboard BEV alone (beyond the paper; docs/safety.md).

No ground-truth mover position reaches a method. The obstacle memory
(:mod:`odg.mapping.obstacle_memory`) registers every frame in the odometry frame. There, an
obstacle point in a cell that was seen as floor within the last ``floor_window_s`` is
**dynamic**: something stands where the floor was just seen. A static obstacle seen for the
first time is not, since its cells were never floor. With ``quiet_s`` set, the cell must also
have held no obstacle in the ``quiet_s`` before: the edge cells of a static box flicker between
floor and obstacle as the viewpoint moves (a face point leaves the cell, then returns), while the
floor a walking person steps onto was clear for longer.

This module does four things with those cells:
1. It clusters the dynamic points of a frame: single linkage at ``link_m``, keeping clusters of
   at least ``min_points``.
2. It associates each cluster with the nearest track within ``gate_m``.
3. It estimates the track's velocity as the least-squares slope of its centroids over the last
   ``window_s``. A static obstacle's centroid jitters by a cell from frame to frame, which would
   read as 0.2 m/s between two frames and reads as a few cm/s over a second.
4. It predicts a confirmed, moving track at constant velocity over ``horizon_s``.

:meth:`MoverTracker.predicted_points` returns the discs swept by the predicted movers. The
memory writes them into the BEV as obstacle points, where the BEV's inflation adds the robot's
radius. The selector and the replanner then avoid where a person will be within the horizon,
not only where they are now.

Pure numpy, in the odometry (world) frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


@dataclass
class Track:
    """One tracked mover, in the odometry frame: centroid ``xy`` (m), velocity ``v`` (m/s), the
    radius of its visible cluster, when it was last seen, and how many frames it was seen in."""

    id: int
    xy: np.ndarray
    v: np.ndarray = field(default_factory=lambda: np.zeros(2))
    radius: float = 0.2
    last_t: float = 0.0
    hits: int = 1
    history: list = field(default_factory=list)  # (t, x, y) of the centroid, the last window_s

    @property
    def speed(self) -> float:
        return float(np.hypot(*self.v))


def cluster_points(xy: np.ndarray, link_m: float) -> list[np.ndarray]:
    """Single-linkage clusters (index arrays) of the points ``xy`` (N, 2) at distance ``link_m``:
    the connected components of the graph joining points within ``link_m`` (scipy)."""
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(xy) == 0:
        return []
    pairs = cKDTree(xy).query_pairs(link_m, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(xy), len(xy)))
    _, labels = connected_components(graph, directed=False)
    return [np.flatnonzero(labels == k) for k in np.unique(labels)]


def _slope(history: np.ndarray) -> np.ndarray:
    """Least-squares velocity (2,) of rows (t, x, y); zero with fewer than 3 rows."""
    if len(history) < 3:
        return np.zeros(2)
    t = history[:, 0] - history[:, 0].mean()
    return (t[:, None] * (history[:, 1:] - history[:, 1:].mean(axis=0))).sum(axis=0) / (t**2).sum()


class MoverTracker:
    """Nearest-neighbour tracking of dynamic-cell clusters with a constant-velocity model."""

    def __init__(self, floor_window_s: float = 1.0, link_m: float = 0.15, min_points: int = 3,
                 gate_m: float = 0.6, window_s: float = 1.0, max_age_s: float = 1.0, min_hits: int = 3,
                 min_speed: float = 0.1, horizon_s: float = 2.0, horizon_step_s: float = 0.25,
                 min_radius: float = 0.15, max_radius: float = 0.4, quiet_s: float | None = None) -> None:
        for name, v in (("floor_window_s", floor_window_s), ("link_m", link_m), ("gate_m", gate_m),
                        ("window_s", window_s), ("max_age_s", max_age_s), ("horizon_step_s", horizon_step_s),
                        ("max_radius", max_radius)):
            if not v > 0:
                raise ValueError(f"movers.{name} must be > 0, got {v}")
        if quiet_s is not None and not quiet_s > 0:
            raise ValueError(f"movers.quiet_s must be > 0 (or null), got {quiet_s}")
        self.quiet_s = None if quiet_s is None else float(quiet_s)
        self.floor_window_s, self.link_m, self.min_points = float(floor_window_s), float(link_m), int(min_points)
        self.gate_m, self.window_s, self.max_age_s = float(gate_m), float(window_s), float(max_age_s)
        self.min_hits, self.min_speed = int(min_hits), float(min_speed)
        self.horizon_s, self.horizon_step_s = float(horizon_s), float(horizon_step_s)
        self.min_radius, self.max_radius = float(min_radius), float(max_radius)
        self.reset()

    def reset(self) -> None:
        self.tracks: list[Track] = []
        self._next_id = 0

    def update(self, dynamic_xy: np.ndarray, t_s: float) -> list[Track]:
        """Associate this frame's dynamic points (N, 2) with the tracks; returns the live tracks."""
        clusters = [c for c in cluster_points(dynamic_xy, self.link_m) if len(c) >= self.min_points]
        pts = np.asarray(dynamic_xy, dtype=np.float64).reshape(-1, 2)
        used: set[int] = set()
        for idx in sorted(clusters, key=len, reverse=True):
            c = pts[idx].mean(axis=0)
            radius = float(np.clip(np.hypot(*(pts[idx] - c).T).max(), self.min_radius, self.max_radius))
            best, best_d = None, self.gate_m
            for k, tr in enumerate(self.tracks):
                if k in used:
                    continue
                d = float(np.hypot(*(c - (tr.xy + tr.v * (t_s - tr.last_t)))))
                if d <= best_d:
                    best, best_d = k, d
            if best is None:
                self.tracks.append(Track(self._next_id, c, radius=radius, last_t=float(t_s),
                                         history=[(float(t_s), *c)]))
                self._next_id += 1
                used.add(len(self.tracks) - 1)
                continue
            tr = self.tracks[best]
            tr.history = [h for h in tr.history if t_s - h[0] <= self.window_s + 1e-9] + [(float(t_s), *c)]
            tr.v = _slope(np.asarray(tr.history))
            tr.xy, tr.radius, tr.last_t, tr.hits = c, max(tr.radius, radius), float(t_s), tr.hits + 1
            used.add(best)
        self.tracks = [tr for tr in self.tracks if t_s - tr.last_t <= self.max_age_s + 1e-9]
        return self.tracks

    def movers(self) -> list[Track]:
        """Confirmed tracks (seen in ``min_hits`` frames) moving at ``min_speed`` or more."""
        return [tr for tr in self.tracks if tr.hits >= self.min_hits and tr.speed >= self.min_speed]

    def predicted_centres(self, t_s: float) -> list[tuple[np.ndarray, float]]:
        """(centres (K, 2), radius) per mover: where it will be from now to ``horizon_s`` ahead."""
        taus = np.arange(0.0, self.horizon_s + 1e-9, self.horizon_step_s)
        out = []
        for tr in self.movers():
            now = tr.xy + tr.v * (t_s - tr.last_t)
            out.append((now[None, :] + taus[:, None] * tr.v[None, :], tr.radius))
        return out
