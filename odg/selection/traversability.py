"""Traversability-based best-direction selection on the BEV grid (paper §3.3.2, Eq. 7).

Candidates ``θ_j = ∠d̂ + φ_j`` with ``φ_j`` evenly spaced over ``[-fan_deg, fan_deg]``. Each is
probed by points every ``resolution`` along the ray, from one cell ahead of the robot centre to
``horizon``, and on two side rails offset by ``±rail_offset``; points off the BEV grid read
UNKNOWN.

* Hard rule: a candidate is inadmissible if any OBSTACLE cell lies within ``near_range`` on the
  ray or a rail.
* Soft rule: ``J = |φ| + λ ρ`` with ``λ = unknown_weight_deg`` (so ``ρ = 1`` is worth 25°) and
  ``ρ`` the fraction of near-range ray samples that are UNKNOWN; ``j* = argmin J`` over admissible
  candidates (ties: smaller ``|φ|``, then the first, i.e. rightmost, candidate).
* Fallback (no admissible candidate, ``fallback=True``): the candidate with the largest
  obstacle-free distance along ray and rails (first OBSTACLE sample, ``horizon`` if none); ties
  by fewer near-range OBSTACLE samples (points out of an inflated zone the robot stands in), then
  smaller ``|φ|``. It never raises.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odg.mapping.bev import OBSTACLE, UNKNOWN, BEVGrid


@dataclass
class Selection:
    """Selected body-frame unit ``direction`` (2,), its offset ``phi_deg`` from ∠d̂, per-candidate
    ``admissible`` (bool), absolute body-frame ``headings_rad`` and ``costs`` J in degrees
    (inf where inadmissible), and whether the ``fallback`` rule chose it."""

    direction: np.ndarray
    phi_deg: float
    admissible: np.ndarray
    headings_rad: np.ndarray
    costs: np.ndarray
    fallback: bool
    passthrough: bool = False  # made by the pass-through selector: d̂ unchanged, no fan probed
    narrow: bool = False  # chosen by the geodesic selector's narrow tier (rails not clear; selection/geodesic.py)

    @property
    def deviated(self) -> bool:
        """The selected heading is not d̂ itself (a deviation, or the fallback rule chose it), or a
        narrow tier chose it (the controller then tracks it, not the policy's own waypoint)."""
        return self.fallback or self.phi_deg != 0.0 or self.narrow


def _unit(d_hat) -> np.ndarray:
    d = np.asarray(d_hat, dtype=np.float64)[:2]
    n = float(np.hypot(*d))
    return d / n if n > 1e-12 else np.array([1.0, 0.0])


class TraversabilitySelector:
    """Two-tier direction selector of Eq. 7 (see module docstring); a
    :class:`~odg.selection.base.Selector`."""

    needs_bev = True

    def __init__(
        self,
        num_headings: int = 37,
        fan_deg: float = 90.0,
        horizon: float = 2.0,
        near_range: float = 1.2,
        rail_offset: float = 0.15,
        unknown_weight_deg: float = 25.0,
    ) -> None:
        if num_headings < 1:
            raise ValueError(f"num_headings must be >= 1, got {num_headings}")
        if near_range > horizon:
            raise ValueError(f"near_range {near_range} must not exceed horizon {horizon}")
        self.num_headings = int(num_headings)
        self.fan_deg = float(fan_deg)
        self.horizon = float(horizon)
        self.near_range = float(near_range)
        self.rail_offset = float(rail_offset)
        self.unknown_weight_deg = float(unknown_weight_deg)
        self.phi_deg = (
            np.linspace(-self.fan_deg, self.fan_deg, self.num_headings)
            if self.num_headings > 1 else np.zeros(1)
        )

    def reset(self) -> None:
        """Stateless: nothing to forget between episodes."""

    def select(self, bev: BEVGrid, d_hat, waypoint=None) -> Selection:
        """Eq. 7 on ``bev`` about ``d_hat``; the waypoint is not used by this rule."""
        return self._decide(*self._probe(bev, d_hat))

    def _probe(self, bev: BEVGrid, d_hat):
        """Candidate headings ``theta`` (J,), their unit vectors ``u`` (J, 2), the sample distances
        ``s`` (K; one every ``res``), the near-range mask ``near`` (K,) and the BEV states ``st``
        (J, 3, K) on the centre ray (line 0) and both rails; then ``res``."""
        d = _unit(d_hat)
        theta = np.arctan2(d[1], d[0]) + np.radians(self.phi_deg)  # (J,)
        res = bev.resolution
        s = np.arange(1, int(np.floor(self.horizon / res + 1e-9)) + 1) * res  # (K,)
        near = s <= self.near_range + 1e-9
        u = np.stack([np.cos(theta), np.sin(theta)], axis=1)  # (J, 2)
        nrm = np.stack([-u[:, 1], u[:, 0]], axis=1)
        offsets = np.array([0.0, self.rail_offset, -self.rail_offset])
        # (J, 3 lines, K, 2): centre ray and both rails
        pts = s[None, None, :, None] * u[:, None, None, :] + offsets[None, :, None, None] * nrm[:, None, None, :]
        return theta, u, s, near, bev.lookup(pts), res

    def _decide(self, theta, u, s, near, st, res) -> Selection:
        """The two tiers of Eq. 7 on a :meth:`_probe`."""
        obst = st == OBSTACLE  # (J, 3, K)
        obst_any = obst.any(axis=1)  # (J, K)
        admissible = ~obst_any[:, near].any(axis=1)
        rho = (st[:, 0, near] == UNKNOWN).mean(axis=1) if near.any() else np.zeros(len(theta))
        costs = np.where(admissible, np.abs(self.phi_deg) + self.unknown_weight_deg * rho, np.inf)

        if admissible.any():
            j = int(np.lexsort((np.abs(self.phi_deg), costs))[0])
            fallback = False
        else:
            hit = np.where(obst_any.any(axis=1), s[np.argmax(obst_any, axis=1)] - res, self.horizon)
            n_near = obst_any[:, near].sum(axis=1)
            j = int(np.lexsort((np.abs(self.phi_deg), n_near, -hit))[0])
            fallback = True
        return Selection(
            direction=u[j].copy(),
            phi_deg=float(self.phi_deg[j]),
            admissible=admissible,
            headings_rad=theta,
            costs=costs,
            fallback=fallback,
        )
