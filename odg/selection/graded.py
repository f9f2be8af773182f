"""Eq. 7 with a graded hard rule (beyond the paper): when no heading is admissible at the
paper's near range ``L_n``, the rule is retried at shorter ranges before the fallback.

In a gap narrower than ``L_n`` (1.2 m) plus the inflation, every candidate of the ±90° fan meets
an inflated obstacle within ``L_n`` and the paper's selector falls back to "the longest free
ray", which can point anywhere and flips from frame to frame. Here the two-tier rule of
:class:`~odg.selection.traversability.TraversabilitySelector` is applied at ``near_range`` and
then at each of ``shorter_ranges`` in turn (descending); the first range at which some candidate
is admissible decides, with the same soft cost. ``fallback`` is reported only when none is.
"""

from __future__ import annotations

from dataclasses import replace

from odg.mapping.bev import BEVGrid
from odg.selection.traversability import Selection, TraversabilitySelector


class GradedTraversabilitySelector(TraversabilitySelector):
    def __init__(self, shorter_ranges=(0.9, 0.6, 0.4), **kw) -> None:
        super().__init__(**kw)
        self.ranges = [float(r) for r in sorted(shorter_ranges, reverse=True) if 0 < float(r) < self.near_range]
        self._rules = [TraversabilitySelector(num_headings=self.num_headings, fan_deg=self.fan_deg,
                                              horizon=self.horizon, near_range=r, rail_offset=self.rail_offset,
                                              unknown_weight_deg=self.unknown_weight_deg) for r in self.ranges]
        self.last_range = self.near_range

    def select(self, bev: BEVGrid, d_hat) -> Selection:
        sel = super().select(bev, d_hat)
        self.last_range = self.near_range
        if not sel.fallback:
            return sel
        for rule in self._rules:
            s = rule.select(bev, d_hat)
            if not s.fallback:
                self.last_range = rule.near_range
                return replace(s)
        return sel
