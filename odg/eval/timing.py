"""Per-stage wall-clock timing of the control loop: ``with clock("encode"): ...``."""

from __future__ import annotations

import contextlib
import time
from collections import defaultdict

import numpy as np

#: stages that make up one control cycle: what the robot's computer does. ``render`` (the
#: simulator drawing the onboard camera's frame, which a real camera delivers) and ``physics`` are
#: the simulator's and stay out; records made before the ``waypoint`` stage existed counted the
#: waypoint update and the render together as ``render``, inside the cycle.
CYCLE_STAGES = ("waypoint", "bev_select", "replan", "encode", "sample", "control", "local_plan")


class StageClock:
    """Collects one duration per ``with clock(name):`` block; :meth:`medians_ms` summarises."""

    def __init__(self) -> None:
        self.samples: dict[str, list[float]] = defaultdict(list)

    @contextlib.contextmanager
    def __call__(self, name: str):
        t = time.perf_counter()
        try:
            yield
        finally:
            self.samples[name].append(time.perf_counter() - t)

    def medians_ms(self) -> dict[str, float]:
        """Median per stage in ms, plus ``cycle``: the sum of the :data:`CYCLE_STAGES` medians."""
        out = {k: float(np.median(v) * 1e3) for k, v in self.samples.items()}
        out["cycle"] = float(sum(out.get(k, 0.0) for k in CYCLE_STAGES))
        return out
