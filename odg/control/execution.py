"""How the policy's samples and the selected direction become the controller's waypoint.

§3.3.2 ends: the selected direction d̂_trav "is then supplied to the direction-cost guidance
... and to the low-level controller". The paper does not say how a *direction* reaches NoMaD's
PD controller, which tracks a *waypoint* (waypoint ``waypoint_index`` of one sample). Rules:

* ``sample="first"``: NoMaD's explore executes sample 0 (the unguided and point-goal baselines,
  and the paper's ablation, which has no d̂_trav);
* ``sample="aligned"``: the sample whose chosen waypoint is best aligned (cosine) with the
  guidance direction (d̂_trav for the full method);
* ``heading="selected"``: when the selector deviated from d̂ (``|φ| > 0`` or its fallback), the
  commanded waypoint keeps the chosen sample's step length but points along d̂_trav, so the
  controller steers where the selector chose; when it did not deviate the sample's own waypoint
  is tracked, so the policy's reactive shape is kept on a clear path;
* ``turn_in_place_deg``: if set, a waypoint more than this many degrees off the robot's
  heading is turned towards on the spot (v = 0) before driving on;
* ``narrow_turn_deg``: if set, a waypoint the selector's narrow tier chose (a gap the rails do not
  fit; :mod:`odg.selection.geodesic`) more than this many degrees off the robot's heading is
  turned towards on the spot first: the centre ray is then the path the robot drives, not an
  arc that swings its body toward the gap's side;
* ``yield_m``: if set, the robot waits (v = w = 0) while the selector finds no admissible heading
  and a tracked mover (:mod:`odg.mapping.mover_tracking`) is within this distance: it lets a
  person pass instead of taking Eq. 7's fallback ray past them;
* ``caution_v``: if set, the forward speed is capped at this while at least
  ``caution_min_cells`` of the BEV's ``hidden_xy`` cells (remembered obstacles off the overhead
  map that this frame does not observe: a person seen standing who may walk on out of view) lie
  within ``caution_m`` and within ``caution_deg`` of the heading. A person timed to meet the
  robot at its speed then crosses ahead of it, into the view, where the tracker finds them;
* ``look_around``: the robot first turns once on the spot (one full turn at ``max_w``) before it
  drives, so the memory and the tracker hold what stands beside and behind the start, which the
  70° view does not show (a person beside the start walks into the robot's flank otherwise);
* ``compensate_latency``: the drive runs the last command for its latency ``h`` before a new one
  takes effect (``sensors.actuation.latency_periods``), so the waypoint is re-expressed in the
  body frame the robot will have then (the last command's arc over ``h``) before the PD law and
  the turn rule read it: a Smith predictor with the robot's measured latency. Without it a turn on
  the spot at ``max_w`` overshoots by up to ``max_w * h`` (14° at 1.9 rad/s and 125 ms) each time
  it stops. Off in every method: on val it cost more goals than contacts (docs/sensors.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from odg.errors import OdgError

SAMPLE_RULES = ("first", "aligned")
HEADING_RULES = ("sample", "selected")


@dataclass(frozen=True)
class Execution:
    sample: str = "first"
    heading: str = "sample"
    turn_in_place_deg: float | None = None
    narrow_turn_deg: float | None = None
    yield_m: float | None = None
    caution_v: float | None = None
    caution_m: float = 2.0
    caution_deg: float = 110.0
    caution_min_cells: int = 3
    look_around: bool = False
    compensate_latency: bool = False

    def __post_init__(self):
        if self.sample not in SAMPLE_RULES:
            raise OdgError(f"execution.sample must be one of {', '.join(SAMPLE_RULES)}, got {self.sample!r}")
        if self.heading not in HEADING_RULES:
            raise OdgError(f"execution.heading must be one of {', '.join(HEADING_RULES)}, got {self.heading!r}")
        if self.narrow_turn_deg is not None and not 0 <= self.narrow_turn_deg <= 180:
            raise OdgError(f"execution.narrow_turn_deg must be in [0, 180] (or null), got {self.narrow_turn_deg}")
        if self.yield_m is not None and not self.yield_m > 0:
            raise OdgError(f"execution.yield_m must be > 0 (or null), got {self.yield_m}")
        if self.caution_v is not None and not self.caution_v >= 0:
            raise OdgError(f"execution.caution_v must be >= 0 (or null), got {self.caution_v}")
        if not self.caution_m > 0 or not 0 < self.caution_deg <= 180 or self.caution_min_cells < 1:
            raise OdgError("execution.caution_m must be > 0, caution_deg in (0, 180] and caution_min_cells >= 1, "
                           f"got {self.caution_m}, {self.caution_deg}, {self.caution_min_cells}")

    def yields(self, fallback: bool, movers_xy) -> bool:
        """Wait this cycle: no admissible heading and a tracked mover within ``yield_m``."""
        if self.yield_m is None or not fallback or movers_xy is None or len(movers_xy) == 0:
            return False
        return bool(np.hypot(*np.asarray(movers_xy, dtype=np.float64).T).min() <= self.yield_m)

    def cautious(self, hidden_xy) -> bool:
        """Cap the speed this cycle: enough hidden cells near and not behind (``caution_v``)."""
        if self.caution_v is None or hidden_xy is None or len(hidden_xy) < self.caution_min_cells:
            return False
        xy = np.asarray(hidden_xy, dtype=np.float64).reshape(-1, 2)
        near = (np.hypot(xy[:, 0], xy[:, 1]) <= self.caution_m) & \
               (np.abs(np.degrees(np.arctan2(xy[:, 1], xy[:, 0]))) <= self.caution_deg)
        return int(near.sum()) >= self.caution_min_cells

    def look_steps(self, max_w: float, dt: float) -> int:
        """Control steps of the turn on the spot at the start (0 without ``look_around``)."""
        return int(math.ceil(2 * math.pi / (max_w * dt) - 1e-9)) if self.look_around else 0

    def choose(self, positions_m: np.ndarray, direction: np.ndarray, waypoint_index: int) -> int:
        """Index of the executed sample: 0 as NoMaD's explore, or the one whose chosen waypoint is
        best aligned (cosine) with ``direction``."""
        if self.sample == "first":
            return 0
        wp = positions_m[:, waypoint_index]
        cos = wp @ direction / (np.linalg.norm(wp, axis=1) + 1e-9)
        return int(np.argmax(cos))

    def waypoint(self, positions_m: np.ndarray, direction: np.ndarray, deviated: bool,
                 waypoint_index: int, ahead: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 narrow: bool = False) -> tuple[int, np.ndarray, bool]:
        """(executed sample, body-frame waypoint for the PD law, turn in place?). ``ahead = (v0,
        w0, h)``: the command in flight and the drive's latency (used by ``compensate_latency``);
        ``narrow``: the selector's narrow tier chose ``direction`` (``narrow_turn_deg``)."""
        k = self.choose(positions_m, direction, waypoint_index)
        wp = np.asarray(positions_m[k, waypoint_index], dtype=np.float64)
        if self.heading == "selected" and deviated:
            d = np.asarray(direction, dtype=np.float64)
            wp = float(np.hypot(*wp)) * d / max(float(np.hypot(*d)), 1e-12)
        if self.compensate_latency and ahead[2] > 0:
            wp = body_ahead(wp, *ahead)
        limit = self.narrow_turn_deg if narrow and self.narrow_turn_deg is not None else self.turn_in_place_deg
        turn = limit is not None and abs(math.degrees(math.atan2(wp[1], wp[0]))) > limit
        return k, wp, bool(turn)


def body_ahead(xy, v: float, w: float, h: float) -> np.ndarray:
    """Body-frame point ``xy`` as seen from the pose the robot reaches after driving (v, w) for
    ``h`` seconds (the arc of a unicycle)."""
    dth = w * h
    if abs(dth) < 1e-9:
        dx, dy = v * h, 0.0
    else:
        r = v / w
        dx, dy = r * math.sin(dth), r * (1.0 - math.cos(dth))
    px, py = float(xy[0]) - dx, float(xy[1]) - dy
    c, s = math.cos(dth), math.sin(dth)
    return np.array([c * px + s * py, -s * px + c * py])
