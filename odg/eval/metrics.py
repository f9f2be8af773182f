"""Episode metrics (paper §4.1.2): success, goal closeness, collision, SPL.

SPL follows habitat-lab / Anderson et al. 2018: ``SPL = S * l / max(p, l)`` with ``S`` the
success indicator, ``l`` the shortest feasible path length on the true scene and ``p`` the
travelled length (``S`` if both are 0; NaN if ``l`` is not finite). ``l`` treats the pushable
post-map obstacles as fixed, so a run that bulldozes one can travel less than ``l`` and score
SPL = 1; ``spl_collision_free = SPL * (no collision)`` is reported beside it for that reason.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

SUCCESS_RADIUS = 0.5


def path_length(xy) -> float:
    """Sum of step displacements of a trajectory ``xy`` (N, 2) (0 for N < 2)."""
    p = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    return float(np.hypot(*np.diff(p, axis=0).T).sum()) if len(p) > 1 else 0.0


def spl(success: bool, shortest: float, travelled: float) -> float:
    """``S * l / max(p, l)``."""
    if not math.isfinite(shortest):
        return float("nan")
    if not success:
        return 0.0
    den = max(travelled, shortest)
    return 1.0 if den <= 0 else float(shortest / den)


@dataclass
class EpisodeMetrics:
    success: bool
    closeness_m: float
    collided: bool
    collisions: int
    spl: float
    path_length_m: float
    shortest_path_m: float
    spl_collision_free: float = 0.0  # SPL if the run touched nothing, else 0

    def to_dict(self) -> dict:
        return asdict(self)


def compute_metrics(
    trajectory_xy,
    goal_xy,
    collisions: int,
    shortest_path_m: float,
    success_radius: float = SUCCESS_RADIUS,
) -> EpisodeMetrics:
    """Metrics of one episode: success iff the final position is within ``success_radius`` of the
    goal (collisions do not matter); collided iff ``collisions > 0``."""
    traj = np.asarray(trajectory_xy, dtype=np.float64).reshape(-1, 2)
    if len(traj) == 0:
        raise ValueError("trajectory is empty; record at least the start position")
    closeness = float(np.hypot(*(traj[-1] - np.asarray(goal_xy, dtype=np.float64)[:2])))
    success = closeness <= success_radius
    p = path_length(traj)
    value = spl(success, float(shortest_path_m), p)
    return EpisodeMetrics(
        success=bool(success),
        closeness_m=closeness,
        collided=int(collisions) > 0,
        collisions=int(collisions),
        spl=value,
        path_length_m=p,
        shortest_path_m=float(shortest_path_m),
        spl_collision_free=value if int(collisions) == 0 else 0.0,
    )


def aggregate(episodes: list[EpisodeMetrics]) -> dict:
    """Mean of every field over ``episodes`` (booleans -> rates; NaNs skipped) plus ``n``."""
    out: dict = {"n": len(episodes)}
    for f in fields(EpisodeMetrics):
        vals = np.array([float(getattr(e, f.name)) for e in episodes], dtype=np.float64)
        finite = vals[~np.isnan(vals)]
        out[f.name] = float(finite.mean()) if finite.size else float("nan")
    return out


# ---------------------------------------------------------------------------------------------
# The BARN benchmark's score (Daffan/the-barn-challenge run.py; odg/sim/gazebo_world.py)

BARN_LEAVE_START_M = 0.1  # the benchmark's clock starts when the robot is this far from the start


def barn_score(success: bool, time_s: float, t_opt_s: float) -> float:
    """BARN's score of one run: ``success * t_opt / clip(t, 2 t_opt, 8 t_opt)``, so 0.5 at best
    (a run at least twice as slow as the reference path at top speed) and 1/16 for a success at
    8 t_opt or later; 0 without success. ``t_opt = l / v_max``: the benchmark uses its reference
    path length and 2 m/s, its Jackal's top speed; the project uses the robot that ran."""
    if not t_opt_s > 0 or not math.isfinite(t_opt_s):
        raise ValueError(f"t_opt must be a finite number > 0, got {t_opt_s!r}")
    if not success:
        return 0.0
    return float(t_opt_s / float(np.clip(time_s, 2.0 * t_opt_s, 8.0 * t_opt_s)))


def barn_clock_s(trajectory_xy, dt: float, leave_m: float = BARN_LEAVE_START_M) -> float:
    """The benchmark's run time of a trajectory sampled every ``dt`` s from its start (row 0): from
    the first sample at least ``leave_m`` from the start to the last sample (the whole duration if
    the robot never left the start)."""
    traj = np.asarray(trajectory_xy, dtype=np.float64).reshape(-1, 2)
    far = np.flatnonzero(np.hypot(*(traj - traj[0]).T) >= leave_m)
    first = int(far[0]) if far.size else 0
    return float((len(traj) - 1 - first) * dt)
