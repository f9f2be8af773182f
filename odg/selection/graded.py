"""Eq. 7 with a graded hard rule (beyond the paper): when no heading is admissible at the
paper's near range ``L_n``, the rule is retried at shorter ranges before the fallback.

In a gap narrower than ``L_n`` (1.2 m) plus the inflation, every candidate of the ±90° fan meets
an inflated obstacle within ``L_n`` and the paper's selector falls back to "the longest free
ray", which can point anywhere and flips from frame to frame. Here the two-tier rule of
:class:`~odg.selection.traversability.TraversabilitySelector` is applied at ``near_range`` and
then at each of ``shorter_ranges`` in turn (descending); the first range at which some candidate
is admissible decides, with the same soft cost. ``fallback`` is reported only when none is.

``side_switch_deg`` (hysteresis): once the selector has deviated to one side of d̂, candidates on
the other side cost this much more until a frame keeps d̂ itself (φ = 0). Without it the
per-frame rule flips sides from one frame to the next in front of an obstacle (the side just
turned away from leaves the view, reads unknown and becomes the cheaper one), and the robot
drives straight on between the two (``runners/collisions.py`` counts these flip-flops).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from odg.mapping.bev import BEVGrid
from odg.selection.traversability import Selection, TraversabilitySelector


class GradedTraversabilitySelector(TraversabilitySelector):
    def __init__(self, shorter_ranges=(0.9, 0.6, 0.4), side_switch_deg: float = 0.0, **kw) -> None:
        super().__init__(**kw)
        self.side_switch_deg = float(side_switch_deg)
        self._side = 0  # sign of the last deviation (0: none)
        self.ranges = [float(r) for r in sorted(shorter_ranges, reverse=True) if 0 < float(r) < self.near_range]
        self._rules = [TraversabilitySelector(num_headings=self.num_headings, fan_deg=self.fan_deg,
                                              horizon=self.horizon, near_range=r, rail_offset=self.rail_offset,
                                              unknown_weight_deg=self.unknown_weight_deg) for r in self.ranges]
        self.last_range = self.near_range

    def reset(self) -> None:
        self._side = 0

    def select(self, bev: BEVGrid, d_hat, waypoint=None) -> Selection:
        sel = self._sticky(super().select(bev, d_hat))
        self.last_range = self.near_range
        if sel.fallback:
            for rule in self._rules:
                s = self._sticky(rule.select(bev, d_hat))
                if not s.fallback:
                    self.last_range = rule.near_range
                    sel = s
                    break
        self._side = 0 if (sel.phi_deg == 0.0 and not sel.fallback) else int(np.sign(sel.phi_deg))
        return sel

    def _sticky(self, sel: Selection) -> Selection:
        """Re-pick among admissible candidates with the side-switch cost added."""
        if sel.fallback or self._side == 0 or self.side_switch_deg <= 0:
            return sel
        costs = sel.costs + np.where(np.sign(self.phi_deg) == -self._side, self.side_switch_deg, 0.0)
        j = int(np.lexsort((np.abs(self.phi_deg), costs))[0])
        th = sel.headings_rad[j]
        return replace(sel, direction=np.array([np.cos(th), np.sin(th)]), phi_deg=float(self.phi_deg[j]),
                       costs=costs)
