"""Eq. 7's fan and hard rule with a geodesic soft rule (beyond the paper; ``method=odg_plus_geo``).

Eq. 7 ranks the admissible headings by their offset ``|φ|`` from d̂ (+ λρ for unknown cells):
the heading *closest to the path direction*. In a dead-end pocket in front of an obstacle that
sits on the path, that rule points into the pocket from every pose inside it: turning toward the
side that looked clear shows an obstacle there, the other side is then the closest admissible one,
and the robot turns on the spot from one side to the other until its time runs out
(``procgen_val_1`` path 1 does this for 25 of its 28 s; the per-step log of that episode shows
φ alternating between -90° and +85° every three cycles).

Here the candidates span ``±fan_deg`` (default ±180°: turning back is a candidate) and each
admissible one (Eq. 7's hard rule at ``near_range``, centre ray and both rails) costs

    J_j = D(p_j) + w_phi · |φ_j|,   p_j = probe · (cos θ_j, sin θ_j)

with ``D`` the obstacle-aware (geodesic) distance from p_j to the active waypoint over the BEV
(:func:`odg.mapping.bev_costmap.bev_costmap`: Nav2-style inflation keeps detours off obstacles,
unknown cells cost ``unknown_factor``); a waypoint beyond the grid is moved onto the largest disc
about the robot inside it. With the obstacle memory (``memory=rolling``) and a BEV window centred
on the robot (``mapper.bev.extent`` with back = forward, as ``odg_plus_geo`` sets it) what the
robot saw stays in the window when it turns on the spot, so ``D`` does not change with the view
and the choice does not flip with it (the paper's window reaches 0.5 m behind the robot only). ``switch_margin_m``: the heading kept from the last frame
(by its offset φ, which is invariant to turning on the spot) wins unless another is better by
this much, and it stays admissible while its centre ray is clear (the rails' test flips from
frame to frame at an inflated edge as the remembered cells are re-rasterised into the turning
window: Schmitt-trigger hysteresis, strict to enter, relaxed to stay). No admissible heading: Eq. 7's fallback (longest obstacle-free ray) over the same fan.
``narrow_gain_m`` (off by default; tried on val and not kept, docs/sensors.md): a heading whose
centre ray alone is clear within ``near_range`` is admissible too when its cost is lower than
every rail-clear heading's by this much, or when no heading has its rails clear. The BEV's obstacles are already inflated by the robot's radius, so the
centre ray is the collision test and the rails are a margin for tracking error; in a gap about as
wide as the inflated obstacles leave, no heading into it keeps both rails clear unless the robot
is aligned with it to a few degrees, and the rails' rule sends the robot back the way it came.
Such a selection has ``narrow=True``: the controller tracks it (``execution.narrow_turn_deg``).
Without a waypoint (a caller that passes only d̂) it is Eq. 7 on the wider fan.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from odg.mapping.bev import OBSTACLE, BEVGrid
from odg.mapping.bev_costmap import bev_costmap
from odg.selection.traversability import Selection, TraversabilitySelector


class GeodesicSelector(TraversabilitySelector):
    """Eq. 7's hard rule with the obstacle-aware distance to the (body-frame) waypoint as the
    soft score (module docstring); the loop passes every selector the waypoint."""

    def __init__(self, probe: float = 0.6, w_phi_m_per_rad: float = 0.05, switch_margin_m: float = 0.1,
                 unknown_factor: float = 1.0, obstacle_factor: float = 50.0, inflation_factor: float = 2.0,
                 clearance_decay: float = 10.0, num_headings: int = 73, fan_deg: float = 180.0,
                 near_range: float = 0.6, narrow_gain_m: float | None = None, **kw) -> None:
        super().__init__(num_headings=num_headings, fan_deg=fan_deg, near_range=near_range, **kw)
        if not probe > 0:
            raise ValueError(f"probe must be > 0, got {probe}")
        self.probe = float(probe)
        self.w_phi = float(w_phi_m_per_rad)
        self.switch_margin = float(switch_margin_m)
        if narrow_gain_m is not None and not narrow_gain_m >= 0:
            raise ValueError(f"narrow_gain_m must be >= 0 or null, got {narrow_gain_m}")
        self.narrow_gain = None if narrow_gain_m is None else float(narrow_gain_m)
        self.field = dict(unknown_factor=float(unknown_factor), obstacle_factor=float(obstacle_factor),
                          inflation_factor=float(inflation_factor), clearance_decay=float(clearance_decay))
        self._prev: int | None = None  # candidate index chosen last frame (φ grid is fixed)

    def reset(self) -> None:
        self._prev = None

    @staticmethod
    def _on_disc(bev: BEVGrid, waypoint) -> np.ndarray:
        """The waypoint, or where the ray to it leaves the largest disc about the robot inside the
        grid: a goal projected onto the grid's rectangular edge would move as the robot turns."""
        w = np.asarray(waypoint, dtype=np.float64)[:2]
        x0, x1, y0, y1 = bev.extent
        radius = min(-x0, x1, -y0, y1) - bev.resolution
        n = float(np.hypot(*w))
        return w if n <= radius or radius <= 0 else w * (radius / n)

    def select(self, bev: BEVGrid, d_hat, waypoint=None) -> Selection:
        _, u, _, near, st, _ = probe = self._probe(bev, d_hat)
        base = self._decide(*probe)
        centre_clear = ~(st[:, 0, near] == OBSTACLE).any(axis=1)
        narrow = self.narrow_gain is not None and waypoint is not None and centre_clear.any()
        if waypoint is None or (base.fallback and not narrow):
            self._prev = None
            return base
        cm = bev_costmap(bev, self._on_disc(bev, waypoint), **self.field)
        r, c = cm.index(self.probe * u)
        raw = cm.goal_dist[r, c].astype(np.float64) + self.w_phi * np.radians(np.abs(self.phi_deg))
        admissible = base.admissible.copy()
        p = self._prev
        if p is not None and not admissible[p]:  # hysteresis: the kept heading needs its centre ray clear only
            admissible[p] = bool(centre_clear[p])
        costs = np.where(admissible, raw, np.inf)
        j = int(np.lexsort((np.abs(self.phi_deg), costs))[0])
        if narrow:
            wide = np.where(centre_clear, raw, np.inf)
            k = int(np.lexsort((np.abs(self.phi_deg), wide))[0])
            if not np.isfinite(costs[j]) or wide[k] + self.narrow_gain < costs[j]:
                self._prev = k
                return replace(base, direction=u[k].copy(), phi_deg=float(self.phi_deg[k]), fallback=False,
                               admissible=admissible | centre_clear, costs=wide, narrow=True)
        if p is not None and np.isfinite(costs[p]) and costs[p] <= costs[j] + self.switch_margin:
            j = p
        self._prev = j
        return replace(base, direction=u[j].copy(), phi_deg=float(self.phi_deg[j]), costs=costs)
