"""The selector stage's interface (§3.3.2, Eq. 7): a BEV and d̂ in, the heading d̂_trav out."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from odg.mapping.bev import BEVGrid
from odg.selection.traversability import Selection


class Selector(Protocol):
    """``select(bev, d_hat, *, waypoint=None) -> Selection`` once per control cycle.

    ``needs_bev``: whether it reads the BEV (the factory gives the method a perception stage only
    when some stage does); ``reset()`` starts an episode afresh (a stateful selector's memory of
    the last frame); ``waypoint`` is the active path waypoint in the body frame, for selectors
    that score headings by it (:class:`~odg.selection.geodesic.GeodesicSelector`)."""

    needs_bev: bool

    def reset(self) -> None:
        ...

    def select(self, bev: BEVGrid | None, d_hat: np.ndarray, waypoint: np.ndarray | None = None) -> Selection:
        ...
