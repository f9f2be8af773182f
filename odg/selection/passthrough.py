"""Pass-through selector: the desired direction d̂ is used unchanged (methods without Eq. 7)."""

from __future__ import annotations

import numpy as np

from odg.mapping.bev import BEVGrid
from odg.selection.traversability import Selection, _unit


class PassThroughSelector:
    """Same interface as :class:`~odg.selection.traversability.TraversabilitySelector`; returns
    the normalised ``d_hat`` with ``phi_deg = 0`` (one candidate, admissible, cost 0)."""

    needs_bev = False  # the episode loop skips the BEV for it

    def select(self, bev: BEVGrid | None, d_hat) -> Selection:
        d = _unit(d_hat)
        return Selection(
            direction=d,
            phi_deg=0.0,
            admissible=np.ones(1, dtype=bool),
            headings_rad=np.array([np.arctan2(d[1], d[0])]),
            costs=np.zeros(1),
            fallback=False,
        )
