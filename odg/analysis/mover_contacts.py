"""Why did the robot touch a person? Contacts with moving obstacles, counted from episode records.

For every contact onset with a mover (``odg/sim/movers.py``; the record's ``moving_obstacles``
and ``contacts`` of kind ``moving_obstacle``), the ``window`` control steps before it are
examined from the record alone:

* **where the mover was**: its schedule in the record (start point, walk to the end point at its
  speed from ``start_t_s``, then standing), at the time of each step's camera frame;
* **in view**: the frustum test of :func:`odg.analysis.collision_causes.visibility` (the onboard
  camera's horizontal and vertical field of view, the depth gate, the BEV grid) on the mover's
  disc, from the robot's true pose;
* **tracked**: a confirmed mover of the method's tracker (the per-step log's ``movers``, body
  frame, odometry pose; :mod:`odg.mapping.mover_tracking`) within ``track_tol_m`` of the mover's
  true centre. A confirmed mover is one the BEV already carries as predicted discs, so tracked
  here means predicted too;
* **what the robot did**: its true speed over the step before the onset, and where on its body
  the contact was (the contact point's bearing from the heading).

Each contact gets one cause, the first that applies:

1. ``never_seen``: not in view at any step of the window (the person came from outside the view);
2. ``seen_no_tracker``: in view, and the method does not track movers (``memory.movers`` unset:
   every method as shipped), so a person is at most a static obstacle to it;
3. ``seen_not_tracked``: in view, the method tracks, but no confirmed track was near it at any
   step of the window;
4. ``seen_tracking_unknown``: in view, the method tracks, and the record has no per-step log (an
   archive) to say whether it had the person;
5. ``tracked_robot_stopped``: tracked, and the robot stood (speed below ``stopped_mps``): the
   person walked into it (movers never yield, the worst case);
6. ``tracked_robot_moving``: tracked, and the robot kept moving into the contact.

Flags beside the cause: ``from_side_or_rear`` (the contact point outside the camera's horizontal
field of view at the onset), ``hidden_at_onset`` (the mover not in view at the onset step) and
``seen_before_window`` (in view at some step from the episode's start to the window: a person seen
earlier, standing or walking, who then left the view) and ``caution_in_window`` (the per-step
log's ``caution``, odg_people's speed cap beside a hidden tall obstacle, on at some step of the
window; None without that log) and ``tall_before_window`` (seen earlier from far enough that the
camera's upper edge, at the person's near surface, reached the method's ``mapper.bev.tall_m``:
the BEV could list the person as tall; None for a method without ``tall_m``). ``tracked`` is
taken at every step of the window, in view or not: a ``never_seen`` contact with a track near it
was predicted by the tracker while hidden (``runners/mover_contacts.py`` counts those, and the
contacts with the robot standing, below ``STOPPED_MPS``).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from odg.analysis.collision_causes import Camera, visibility
from odg.planning.waypoints import body_xy

KIND = "moving_obstacle"  # a mover's contact kind in the records (odg.sim.movers.KIND; analysis reads records only)
CAUSES = ("never_seen", "seen_no_tracker", "seen_not_tracked", "seen_tracking_unknown", "tracked_robot_stopped", "tracked_robot_moving")


def mover_position(mover: dict, t_s: float) -> np.ndarray:
    """Where the schedule of a ``moving_obstacles`` record puts the mover at ``t_s`` (its start
    point until ``start_t_s``, then walking to ``end_xy`` at ``speed`` and standing there); the
    same rule as :meth:`odg.sim.movers.Mover.position`."""
    a, b = np.asarray(mover["start_xy"], dtype=np.float64), np.asarray(mover["end_xy"], dtype=np.float64)
    length = float(np.hypot(*(b - a)))
    start = mover.get("start_t_s")
    if start is None or length == 0.0:
        return a
    walked = float(np.clip((t_s - float(start)) * float(mover["speed"]), 0.0, length))
    return a + walked * (b - a) / length


def disc(centre: np.ndarray, radius: float, n: int = 16) -> np.ndarray:
    """The disc as a convex polygon (n, 2) for the frustum test."""
    ang = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return np.asarray(centre)[None, :] + radius * np.stack([np.cos(ang), np.sin(ang)], axis=-1)


STOPPED_MPS = 0.05  # a robot slower than this over the step before the onset stood still


@dataclass
class MoverContact:
    episode: str
    body: str
    step: int
    cause: str
    views: list  # visibility at each window step, oldest first
    tracked: list | None  # a confirmed track near the mover at each window step; None: no tracker, or no log
    robot_speed_mps: float  # true speed over the step before the onset
    mover_speed_mps: float
    contact_bearing_deg: float  # the contact point's bearing from the robot's heading at the onset
    from_side_or_rear: bool = False
    hidden_at_onset: bool = False
    seen_before_window: bool = False
    caution_in_window: bool | None = None
    tall_before_window: bool | None = None

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def classify(record: dict, window: int = 8, track_tol_m: float = 0.5, stopped_mps: float = STOPPED_MPS) -> list[MoverContact]:
    """One :class:`MoverContact` per onset of a contact with a mover in ``record`` (a record from a
    sweep dir or an archive: without the per-step log, ``tracked`` is None)."""
    events = [e for e in record.get("contacts", []) if e.get("kind") == KIND]
    if not events:
        return []
    movers = {int(m["index"]): m for m in record.get("moving_obstacles") or []}
    cam = Camera.from_config(record.get("config", {}))
    traj = np.asarray(record["trajectory"], dtype=np.float64)
    odom = np.asarray(record.get("odometry") or record["trajectory"], dtype=np.float64)
    dt = float(record["sim_time_s"]) / max(1, int(record["steps"]))
    log = record.get("log") or {}
    tracker = (record.get("config", {}).get("memory") or {}).get("movers") is not None  # {} is the defaults
    tracks = log.get("movers") if tracker else None  # per step: body-frame centres of the confirmed movers
    name = f"{record.get('method')} {record.get('env')} p{record.get('path')} s{record.get('seed')}"
    out = []
    for e in events:
        m = movers[int(e["index"])]
        onset = int(e["step"])  # 1-based step in which the contact began; its frame's pose is traj[onset-1]
        steps = list(range(max(1, onset - window + 1), onset + 1))
        views, tracked = [], [] if tracks else None
        for s in steps:
            centre = mover_position(m, (s - 1) * dt)
            views.append(visibility(traj[s - 1], disc(centre, float(m["radius"])), float(m["height"]), cam))
            if tracked is not None:
                est = np.asarray(tracks[s - 1] if s - 1 < len(tracks) else [], dtype=np.float64).reshape(-1, 2)
                near = est.size and np.hypot(*(est - body_xy(odom[s - 1], centre)).T).min() <= track_tol_m
                tracked.append(bool(near))
        earlier = [s for s in range(1, steps[0]) if visibility(
            traj[s - 1], disc(mover_position(m, (s - 1) * dt), float(m["radius"])), float(m["height"]), cam) == "in_view"]
        before = bool(earlier)
        tall_m = ((record.get("config", {}).get("mapper") or {}).get("bev") or {}).get("tall_m")
        tall = None if tall_m is None else any(
            cam.top_height(traj[s - 1], mover_position(m, (s - 1) * dt), float(m["radius"])) >= float(tall_m)
            for s in earlier)
        i = max(1, min(onset - 1, len(traj) - 1))  # the step before the onset's (a mover shoves the robot in it)
        speed = float(np.hypot(*(traj[i, :2] - traj[i - 1, :2]))) / dt
        x, y, yaw = traj[onset - 1]
        px, py = e.get("point_xy") or mover_position(m, (onset - 1) * dt)
        bearing = math.degrees((math.atan2(py - y, px - x) - yaw + math.pi) % (2 * math.pi) - math.pi)
        if all(v != "in_view" for v in views):
            cause = "never_seen"
        elif not tracker:
            cause = "seen_no_tracker"
        elif tracked is None:
            cause = "seen_tracking_unknown"
        elif not any(tracked):
            cause = "seen_not_tracked"
        else:
            cause = "tracked_robot_stopped" if speed < stopped_mps else "tracked_robot_moving"
        caution = log.get("caution")
        out.append(MoverContact(name, e["body"], onset, cause, views, tracked, round(speed, 3), float(m["speed"]),
                                round(bearing, 1), from_side_or_rear=abs(bearing) > cam.hfov_deg / 2,
                                hidden_at_onset=views[-1] != "in_view", seen_before_window=before,
                                tall_before_window=tall,
                                caution_in_window=None if caution is None else
                                any(bool(caution[s - 1]) for s in steps if s - 1 < len(caution))))
    return out


def breakdown(records: list[dict], **kw) -> tuple[Counter, list[MoverContact]]:
    """Counts of each cause over all records (every cause present) and the cases."""
    cases = [c for r in records for c in classify(r, **kw)]
    counts = Counter({k: 0 for k in CAUSES})
    counts.update(c.cause for c in cases)
    return counts, cases
