"""The robot's pose corrected against the overhead map M (beyond the paper; docs/sensors.md).

The paper tracks the pose by odometry from the known start (§3.3.1). A drive that slips where
the encoders do not see it (``sensors.actuation``) or an odometry with systematic errors
(``episode.odometry_noise``) leaves that pose off by decimetres after a few metres: the robot
follows its path displaced, and stops where its odometry, not the world, says the goal is. M
already holds the room's walls and furniture, and the onboard camera sees their faces, so the
pose can be corrected by matching the two, as AMCL's likelihood-field model does with a laser
scan (Thrun, Burgard & Fox, *Probabilistic Robotics*, §6.4):

* the field, made once per map with OpenCV's distance transform: ``L(p) = exp(-D(p)^2 /
  2 sigma^2)``, ``D`` the distance to the nearest **edge** of M (:func:`edge_field`: the faces
  of walls and furniture);
* the scan: the onboard frame's points between ``z_high`` and ``z_max`` within ``max_range_m``
  (stereo noise grows as z^2), one per 5 cm cell, at most ``max_points``; of these, the points
  within ``max_dist_m`` of an edge at the odometry pose (a gate chosen on val);
* the match: every ``period`` control cycles, the mean of ``L`` over the scan at each candidate
  pose on a grid around the odometry pose (``window_m``, ``window_deg``; then a finer grid
  around the best), less a small ``prior`` on the size of the correction; where the candidates
  that score within ``ambiguity`` of the best spread along a direction (a single wall seen: any
  pose along it fits), the correction along that direction is dropped, and the yaw's likewise;
* the update: the best pose replaces the odometry pose, scaled by ``gain``, when the scan has
  ``min_points`` points, scores ``min_score`` or better and beats the uncorrected pose by
  ``min_gain``; with ``confirm_m``, only when the previous match proposed a correction within
  ``confirm_m`` of this one (a drift persists from one match to the next, a chance fit of one
  view seldom does).

Why high points and edges, measured on randobs runs under ``sensors=realistic``: M is what the
overhead camera sees from above, a tabletop's footprint, while the onboard camera, 0.25 m up,
sees under it (its underside, its legs, the floor beneath). With every obstacle point and a
field of the distance to any non-FREE cell, points inside M's thick footprints, walls and
occlusion shadows scored 1 wherever they fell, so a pose shifted toward the faces cost nothing:
matches 0.15 m off the true pose scored above it; adding the floor seen in front of faces
pulled the match by the floor under a table. Above ``z_high`` (0.85 m: tabletops are 0.75 m,
the post-map boxes at most 0.8 m) the camera sees only what stands from the floor up, walls and
tall furniture, whose faces are where M's edges are; the edge field then costs a shift either
way. The camera sees that high only from ~1.9 m on.

A grid search instead of AMCL's particle filter or ICP: the correction is small between two
matches (the drive errs by a few per cent of 0.3 m/s), the search is exhaustive over that
window (no local minimum to fall into), deterministic, and cheap (~10^5 lookups).
Pure numpy and OpenCV.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np

from odg.mapping.backproject import D_MAX, D_MIN, backproject_xyh
from odg.mapping.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid


@dataclass(frozen=True)
class Correction:
    """One accepted match: the pose change (dx, dy in the world frame, m; dyaw, rad) and the
    scan's score before and after it, from ``points`` scan points."""

    t_s: float
    delta: tuple[float, float, float]
    score_before: float
    score_after: float
    points: int


def edge_field(grid: OccupancyGrid, sigma_m: float) -> np.ndarray:
    """``exp(-D^2 / 2 sigma^2)`` per cell of M (float32), ``D`` the distance to M's nearest edge
    cell (1 on such cells): a cell that is not FREE beside a FREE one (a wall, which the overhead
    camera sees edge-on and M holds as UNKNOWN; a face of furniture), or an OCCUPIED cell beside
    an UNKNOWN one (a face on the side of its occlusion shadow). Beyond M's extent is UNKNOWN."""
    g = np.pad(grid.grid, 1, constant_values=UNKNOWN)
    free, occ = (g == FREE).astype(np.uint8), (g == OCCUPIED).astype(np.uint8)
    k = np.ones((3, 3), np.uint8)
    edge = ((1 - free) & cv2.dilate(free, k)) | (occ & cv2.dilate((1 - free) & (1 - occ), k))
    d = cv2.distanceTransform((1 - edge).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)[1:-1, 1:-1]
    return np.exp(-((d * grid.resolution) ** 2) / (2.0 * sigma_m**2)).astype(np.float32)


def scan_points(x: np.ndarray, y: np.ndarray, keep: np.ndarray, *, cell_m: float, max_points: int) -> np.ndarray:
    """Body-frame points (K, 2) of the back-projected pixels ``keep`` selects, one per ``cell_m``
    cell (its centre), at most ``max_points`` taken evenly from the cells in row-major order."""
    if not keep.any():
        return np.zeros((0, 2))
    cells = np.unique(np.floor(np.stack([x[keep], y[keep]], axis=-1) / cell_m).astype(np.int64), axis=0)
    if len(cells) > max_points:
        cells = cells[np.linspace(0, len(cells) - 1, max_points).round().astype(np.int64)]
    return (cells + 0.5) * cell_m


def ringed(field: np.ndarray) -> np.ndarray:
    """``field`` with a ring of zeros around it, what :func:`field_values` and
    :func:`match_scores` look up: every index clipped into the ring reads 0 (off M), so a lookup
    is one gather, with no mask."""
    return np.pad(np.asarray(field, dtype=np.float32), 1)


def field_values(field: np.ndarray, grid: OccupancyGrid, points: np.ndarray, pose) -> np.ndarray:
    """The :func:`ringed` field at each body-frame point (N, 2) seen from ``pose`` (0 off M)."""
    c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
    wx = float(pose[0]) + c * points[:, 0] - s * points[:, 1]
    wy = float(pose[1]) + s * points[:, 0] + c * points[:, 1]
    return _cells(field, (wx - grid.origin_xy[0]) / grid.resolution, (wy - grid.origin_xy[1]) / grid.resolution)


def match_scores(field: np.ndarray, grid: OccupancyGrid, points: np.ndarray, pose,
                 offsets_xy: np.ndarray, dyaws: np.ndarray) -> np.ndarray:
    """Mean :func:`ringed` field value of the body-frame ``points`` (N, 2) at every candidate pose
    ``(pose.x + dx, pose.y + dy, pose.yaw + dyaw)``: (len(dyaws), len(offsets_xy))."""
    yaw = float(pose[2]) + np.asarray(dyaws, dtype=np.float64)
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    res = grid.resolution  # in cells from M's origin, float32 (exact to ~1e-5 cells at room scale): the (T, K, N) arrays are the cost
    rx = ((c * points[None, :, 0] - s * points[None, :, 1]) / res).astype(np.float32)  # (T, N) offsets from the centre
    ry = ((s * points[None, :, 0] + c * points[None, :, 1]) / res).astype(np.float32)
    ox = ((float(pose[0]) + offsets_xy[:, 0] - grid.origin_xy[0]) / res).astype(np.float32)  # (K,)
    oy = ((float(pose[1]) + offsets_xy[:, 1] - grid.origin_xy[1]) / res).astype(np.float32)
    return _cells(field, rx[:, None, :] + ox[None, :, None], ry[:, None, :] + oy[None, :, None]).mean(axis=-1)


def _cells(ringed_field: np.ndarray, cx: np.ndarray, cy: np.ndarray) -> np.ndarray:
    """A :func:`ringed` field at continuous cell coordinates of M (any shape)."""
    rows, cols = ringed_field.shape
    col = np.clip(np.floor(cx) + 1, 0, cols - 1).astype(np.int32)
    row = np.clip(np.floor(cy) + 1, 0, rows - 1).astype(np.int32)
    return np.take(ringed_field, row * np.int32(cols) + col)


def _axis(half: float, step: float) -> np.ndarray:
    n = int(round(half / step))
    return np.arange(-n, n + 1, dtype=np.float64) * step


class Localizer(Protocol):
    """``reset(start_pose, grid)`` once per episode (``grid``: the overhead map M);
    ``correct(depth_frame, odometry_pose, t_s)`` once per cycle -> the corrected pose, or None.
    ``active`` False: the loop neither asks it nor logs it (the paper's dead reckoning)."""

    active: bool
    events: list

    def reset(self, start_pose, grid: OccupancyGrid | None = None) -> None:
        ...

    def correct(self, frame, pose, t_s: float) -> np.ndarray | None:
        ...


class DeadReckoning:
    """No correction: the pose is the odometry's (the paper, §3.3.1)."""

    active = False
    events: list = []  # never appended to: nothing is corrected

    def reset(self, start_pose, grid: OccupancyGrid | None = None) -> None:
        pass

    def correct(self, frame, pose, t_s: float) -> None:
        return None


class MapLocalizer:
    """The odometry pose matched against M every ``period`` cycles (module docstring)."""

    active = True

    def __init__(self, period: int = 4, window_m: float = 0.25, step_m: float = 0.05, window_deg: float = 4.0,
                 step_deg: float = 1.0, refine: bool = True, sigma_m: float = 0.05, z_high: float = 0.85,
                 z_max: float = 2.0, max_range_m: float = 4.0, max_points: int = 300, min_points: int = 30,
                 min_score: float = 0.5, min_gain: float = 0.02, gain: float = 1.0, prior: float = 0.02,
                 max_dist_m: float | None = 0.3, ambiguity: float = 0.03, max_spread_m: float = 0.05,
                 max_spread_deg: float = 1.0, confirm_m: float | None = None, d_min: float = D_MIN,
                 d_max: float = D_MAX) -> None:
        for name, v in (("period", period), ("window_m", window_m), ("step_m", step_m), ("step_deg", step_deg),
                        ("sigma_m", sigma_m), ("max_range_m", max_range_m), ("max_points", max_points),
                        ("max_dist_m", 1.0 if max_dist_m is None else max_dist_m)):
            if not v > 0:
                raise ValueError(f"localizer.{name} must be > 0, got {v}")
        if not 0.0 < gain <= 1.0:
            raise ValueError(f"localizer.gain must be in (0, 1], got {gain}")
        self.period, self.refine = int(period), bool(refine)
        self.window_m, self.step_m = float(window_m), float(step_m)
        self.window_rad, self.step_rad = math.radians(window_deg), math.radians(step_deg)
        self.sigma_m, self.z_high, self.z_max = float(sigma_m), float(z_high), float(z_max)
        self.max_range_m, self.max_points, self.min_points = float(max_range_m), int(max_points), int(min_points)
        self.min_score, self.min_gain, self.gain, self.prior = float(min_score), float(min_gain), float(gain), float(prior)
        self.max_dist_m = None if max_dist_m is None else float(max_dist_m)
        self.d_min, self.d_max = float(d_min), float(d_max)
        self.ambiguity, self.max_spread_m = float(ambiguity), float(max_spread_m)
        self.max_spread_rad = math.radians(max_spread_deg)
        if confirm_m is not None and not confirm_m > 0:
            raise ValueError(f"localizer.confirm_m must be > 0 (or null), got {confirm_m}")
        self.confirm_m = None if confirm_m is None else float(confirm_m)
        self._proposed: np.ndarray | None = None
        self._grid: OccupancyGrid | None = None
        self._field: np.ndarray | None = None  # M's edge_field, ringed
        self.events: list[Correction] = []

    def reset(self, start_pose, grid: OccupancyGrid | None = None) -> None:
        self._grid = grid
        self._field = None if grid is None else ringed(edge_field(grid, self.sigma_m))
        self._cycle = 0
        self._proposed = None
        self.events = []

    def scan(self, frame) -> np.ndarray:
        """The body-frame points (K, 2) of an onboard depth ``frame`` that the match uses."""
        x, y, h = backproject_xyh(frame.depth, frame.intrinsics, frame.calibration, d_min=self.d_min, d_max=self.d_max)
        keep = (h > self.z_high) & (h < self.z_max) & (x * x + y * y <= self.max_range_m**2)
        return scan_points(x, y, keep, cell_m=self._grid.resolution, max_points=self.max_points)

    def correct(self, frame, pose, t_s: float) -> np.ndarray | None:
        """The corrected pose for this cycle's onboard depth ``frame`` (a
        :class:`~odg.sim.world.DepthFrame`) at odometry ``pose``, or None (no match this cycle)."""
        self._cycle += 1
        if self._field is None or (self._cycle - 1) % self.period:
            return None
        return self.correct_scan(self.scan(frame), pose, t_s)

    def correct_scan(self, points: np.ndarray, pose, t_s: float) -> np.ndarray | None:
        """:meth:`correct` for a scan already taken (body-frame points, (K, 2))."""
        pose = np.asarray(pose, dtype=np.float64)
        points = self.explained(points, pose)
        if len(points) < self.min_points:
            return None
        before = float(self.scores(points, pose, np.zeros((1, 2)), np.zeros(1))[0, 0])
        best, keep_xy, keep_yaw = self._search(points, pose, np.zeros(3), self.window_m, self.step_m, self.window_rad,
                                               self.step_rad, constrained=True)
        if self.refine:
            best = self._search(points, pose, best, self.step_m, self.step_m / 4, self.step_rad, self.step_rad / 4)[0]
        best = np.array([*(keep_xy @ best[:2]), best[2] if keep_yaw else 0.0])
        after = float(self.scores(points, pose, best[None, :2], best[2:])[0, 0])
        if after < self.min_score or self._adjusted(after, best) - before < self.min_gain:
            self._proposed = None
            return None
        if self.confirm_m is not None:  # the previous match must have proposed nearly the same
            previous, self._proposed = self._proposed, best
            if previous is None or np.hypot(*(best[:2] - previous[:2])) > self.confirm_m:
                return None
            self._proposed = None  # applied: the next match proposes from the corrected pose
        delta = self.gain * best
        self.events.append(Correction(float(t_s), tuple(round(float(d), 4) for d in delta), round(before, 4),
                                      round(after, 4), len(points)))
        out = pose + delta
        out[2] = (out[2] + math.pi) % (2 * math.pi) - math.pi
        return out

    def explained(self, points: np.ndarray, pose) -> np.ndarray:
        """The scan without the points farther than ``max_dist_m`` from an edge of M at ``pose``
        (None: every point). Such a point, left in, scores 0 at the true pose and may pull the
        match toward a pose that lays it on an edge; but once the pose is off by more than
        ``max_dist_m`` the gate drops the very points that would correct it. On the val offices
        without the gate: SR 0.93 at twice the realistic drive error (0.80 with it), but 0.93 under
        sensors=realistic (1.00 with it); kept (docs/sensors.md)."""
        if self.max_dist_m is None:
            return points
        return points[field_values(self._field, self._grid, points, pose) >= math.exp(-0.5 * (self.max_dist_m / self.sigma_m) ** 2)]

    def scores(self, points: np.ndarray, pose, offsets_xy: np.ndarray, dyaws: np.ndarray) -> np.ndarray:
        """The mean field value of ``points`` at each candidate pose: (T, K)."""
        return match_scores(self._field, self._grid, points, pose, offsets_xy, dyaws)

    def _adjusted(self, score, delta) -> np.ndarray:
        """``score`` less the prior on the correction's size (``prior`` at the window's edge)."""
        delta = np.asarray(delta, dtype=np.float64)
        size = (delta[..., 0] ** 2 + delta[..., 1] ** 2) / self.window_m**2 + (delta[..., 2] / max(self.window_rad, 1e-9)) ** 2
        return score - self.prior * size

    def _search(self, points: np.ndarray, pose: np.ndarray, centre: np.ndarray, half_m: float, step_m: float,
                half_rad: float, step_rad: float, constrained: bool = False):
        """The best (dx, dy, dyaw) on the grid of ``half_*`` / ``step_*`` around ``centre``; with
        ``constrained``, also what the scan constrains (:meth:`_constrained`)."""
        ax, ath = _axis(half_m, step_m), _axis(half_rad, step_rad)
        gx, gy = np.meshgrid(ax, ax, indexing="ij")
        offsets = np.stack([gx.ravel(), gy.ravel()], axis=-1) + centre[:2]
        dyaws = ath + centre[2]
        raw = self.scores(points, pose, offsets, dyaws)
        adj = self._adjusted(raw, np.concatenate([np.broadcast_to(offsets[None], (len(dyaws), len(offsets), 2)),
                                                  np.broadcast_to(dyaws[:, None, None], (len(dyaws), len(offsets), 1))], axis=-1))
        t, k = np.unravel_index(int(np.argmax(adj)), adj.shape)
        best = np.array([offsets[k, 0], offsets[k, 1], dyaws[t]])
        return (best, *self._constrained(raw, offsets, dyaws)) if constrained else (best, None, None)

    def _constrained(self, raw: np.ndarray, offsets: np.ndarray, dyaws: np.ndarray) -> tuple[np.ndarray, bool]:
        """(P, yaw): the projection (2 x 2) onto the directions of (dx, dy) the scan constrains,
        and whether it constrains the yaw. The candidates scoring within ``ambiguity`` of the
        best are as good as it given the noise; along a direction where they spread wider than
        ``max_spread_m`` (std), as along a single wall, no correction is made (degeneracy-aware
        matching, Zhang, Kaess & Singh, ICRA 2016); the yaw likewise with ``max_spread_deg``."""
        t, k = np.nonzero(raw >= raw.max() - self.ambiguity)
        xy, yaw = offsets[k], dyaws[t]
        w, v = np.linalg.eigh(np.cov(xy.T, bias=True) if len(xy) > 1 else np.zeros((2, 2)))
        firm = v[:, np.sqrt(np.clip(w, 0.0, None)) <= self.max_spread_m]
        return firm @ firm.T, bool(yaw.std() <= self.max_spread_rad)
