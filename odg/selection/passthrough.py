"""Pass-through selector: the desired direction d̂ is used unchanged (methods without Eq. 7)."""

from __future__ import annotations

import numpy as np

from odg.mapping.bev import BEVGrid
from odg.selection.traversability import Selection, _unit


class PassThroughSelector:
    """A :class:`~odg.selection.base.Selector` that returns ``d_hat`` (normalised; a unit d̂ as
    the loop's is kept bit for bit, not divided again by its norm) with ``phi_deg = 0`` (one
    candidate, admissible, cost 0), marked ``passthrough``."""

    needs_bev = False  # reads no BEV: a method with it and nothing else gets no perception stage

    def reset(self) -> None:
        """Stateless."""

    def select(self, bev: BEVGrid | None, d_hat, waypoint=None) -> Selection:
        d = np.asarray(d_hat, dtype=np.float64)[:2]
        if abs(float(np.hypot(*d)) - 1.0) > 1e-12:
            d = _unit(d)
        return Selection(
            direction=d,
            phi_deg=0.0,
            admissible=np.ones(1, dtype=bool),
            headings_rad=np.array([np.arctan2(d[1], d[0])]),
            costs=np.zeros(1),
            fallback=False,
            passthrough=True,
        )
