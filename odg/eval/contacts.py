"""Contact events of an episode: which body was touched, when, for how long, how hard.

A contact *event* with one body starts at the first physics sub-step in contact and ends at
the first control step without contact with that body. The paper's collision measure (CR: the
run touched anything) is unchanged; events add what a reviewer needs to tell a graze from an
impact. An event is an **impact** if its largest penetration reaches ``impact_penetration_m``,
its largest normal force reaches ``impact_force_n``, or (post-map obstacles) the body was pushed
by at least ``impact_push_m`` during the event; otherwise a **graze**. The thresholds are fixed
constants, stated in every record (``contact_rules``), never tuned per result.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import asdict, dataclass, field

import numpy as np

from odg.sim.movers import KIND as MOVING_KIND  # counted only in episodes that have movers

KINDS = ("wall", "furniture", "post_map_obstacle")
IMPACT_PENETRATION_M = 0.005
IMPACT_FORCE_N = 20.0
IMPACT_PUSH_M = 0.02


@dataclass
class ContactEvent:
    body: str
    kind: str
    index: int  # index within its kind (post-map obstacle k, furniture item k, wall k)
    step: int  # control step (1-based) in which it began
    t_s: float  # episode time of the first sub-step in contact
    duration_s: float = 0.0
    steps: int = 1  # control steps it spans
    max_penetration_m: float = 0.0
    max_normal_force_n: float = 0.0
    point_xy: tuple[float, float] = (0.0, 0.0)
    pushed_m: float = 0.0  # displacement of the body during the event (post-map obstacles)
    impact: bool = False

    def to_dict(self) -> dict:
        d = asdict(self)
        d["point_xy"] = [round(float(v), 4) for v in self.point_xy]
        return d


@dataclass
class ContactLog:
    """Fed once per control step with :class:`~odg.sim.world.StepResult` data; ``start_xy`` are
    the post-map obstacles' positions before the first step (``World.post_map_positions``)."""

    bodies: dict  # body id -> BodyInfo
    physics_dt: float
    start_xy: np.ndarray
    events: list[ContactEvent] = field(default_factory=list)
    contact_time_s: float = 0.0
    _open: dict = field(default_factory=dict)  # body id -> (event, obstacle position at onset)

    def __post_init__(self):
        self._last_xy = np.asarray(self.start_xy, dtype=np.float64).reshape(-1, 2)

    def update(self, step: int, t0_s: float, contacts: dict, contact_time_s: float, post_map_xy: np.ndarray) -> None:
        """One control step that began at episode time ``t0_s``; ``post_map_xy`` after it."""
        self.contact_time_s += float(contact_time_s)
        for b in [b for b in self._open if b not in contacts]:
            self._close(b)
        for b, c in contacts.items():
            if b not in self._open:
                info = self.bodies.get(b)
                name, kind, idx = (info.name, info.kind, info.index) if info else (f"body_{b}", "unknown", -1)
                ev = ContactEvent(name, kind, idx, step, t0_s + c.first_substep * self.physics_dt,
                                  steps=0, point_xy=c.point_xy)
                onset = self._last_xy[idx].copy() if kind == "post_map_obstacle" else None
                self._open[b] = (ev, onset)
                self.events.append(ev)
            ev = self._open[b][0]
            ev.steps += 1
            ev.duration_s += c.substeps * self.physics_dt
            ev.max_penetration_m = max(ev.max_penetration_m, c.max_penetration_m)
            ev.max_normal_force_n = max(ev.max_normal_force_n, c.max_normal_force_n)
        self._last_xy = np.asarray(post_map_xy, dtype=np.float64).reshape(-1, 2)

    def _close(self, b: int) -> None:
        ev, onset = self._open.pop(b)
        if onset is not None:
            ev.pushed_m = float(np.hypot(*(self._last_xy[ev.index] - onset)))
        ev.impact = bool(ev.max_penetration_m >= IMPACT_PENETRATION_M or ev.max_normal_force_n >= IMPACT_FORCE_N
                         or ev.pushed_m >= IMPACT_PUSH_M)

    def finish(self) -> list[ContactEvent]:
        for b in list(self._open):
            self._close(b)
        return self.events


def summarise(events: list[ContactEvent], kinds: tuple[str, ...] = KINDS) -> dict:
    """Per-kind counts of events and impacts (every kind of ``kinds`` present, zeros included)."""
    n = Counter(e.kind for e in events)
    imp = Counter(e.kind for e in events if e.impact)
    return {"collisions_by_kind": {k: int(n.get(k, 0)) for k in kinds},
            "impacts_by_kind": {k: int(imp.get(k, 0)) for k in kinds},
            "grazes": int(sum(1 for e in events if not e.impact)),
            "impacts": int(sum(1 for e in events if e.impact))}


CONTACT_RULES = {"impact_penetration_m": IMPACT_PENETRATION_M, "impact_force_n": IMPACT_FORCE_N,
                 "impact_push_m": IMPACT_PUSH_M}
